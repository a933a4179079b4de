"""The stacking test of chapter 6 (thesis §6.9): stack two blocks with the moving stereo head.

"The average linear speed of the hand and the head is 16 mm/s.  The slow
speed of the hand in mating blocks is 3 mm/s.  The average sampling rate of
the visual feedback ranges from 8 Hz, with a window 200×318 pixels, to 12.5
Hz, with a window 40×40 pixels whilst mating blocks ... The number of
iterations of the hand movement to reach a specified goal is 3-4 moves.  The
accuracy in stacking the blocks is 1-2 mm.  When mating the blocks, the
final gap is less than 1 mm before the hand releases the block" (§6.9).

This file is the experiment's logic: each trial runs ``stack-two-blocks``'s
sequence (so it can count what each step did) on a cell the caller (the
composition root, ``somass/cli.py``) builds, and reads the truth only through
the callbacks it is handed (``sim.active_score``): the gap when the fingers
opened, the stack's offset and yaw, whether a camera saw the blocks merged.
``view_gap`` chooses ``view-gap`` (the thesis's tilt) or ``view-gap-edges``
(§7.5's alternative).  The feedback rates are simulated time per grab,
measured through the clock: a full frame and a 40 × 40 window, and the rate
``mate-blocks`` actually looked at while the hand came down (it looks less
often while the gap is wide).

Why our rates are not the thesis's 8 Hz and 12.5 Hz: the simulated grabber
charges a grab the frame period (40 ms) times the window's share of the
frame, at least a sixteenth (``sim/grabber.py``), and no processing time, so
a full frame is 25 Hz and a 40 × 40 window 400 Hz of simulated time.  The
thesis's rates were bound by processing on the Sun (§6.9); nothing here is
fitted to them.  Beside them the experiment prints the rate bound by *our*
processing: one over the CPU time of a look's image processing (the wood
shapes of a full frame, ``seeing.shapes``; the gap in a 40 × 40 window,
``seeing.gap_band``), rendering excluded (the simulator's cost, the camera's
on the robot), the median of :data:`CPU_REPEATS` looks at the end of the trial.

:func:`command` runs the trials on the trials machinery (``--workers``,
``--db``): each trial is built from its own seed alone, so the results do not
depend on the number of workers (``tests/active/test_experiment_workers.py``).
"""
from __future__ import annotations

import csv
import io
import time
from dataclasses import asdict, dataclass, field
from typing import Any, Callable, Iterable, Mapping

import numpy as np

from somass.context import Context
from somass.devices import Cell
from somass.experiments.stored import CommandError, stored
from somass.registry import ModuleFailure, Ref

#: The thesis's figures (§6.9).
THESIS = {"position_error_mm": "1-2", "gap_mm": "< 1", "moves": "3-4", "hz_full": 8.0, "hz_window": 12.5,
          "window_full": "200x318", "window_small": "40x40"}

#: mm the head rises round the blocks before align-blocks (stack-two-blocks' head-vertical(y))
RISE = 120.0
#: the module view-gap is done by, per --view-gap
VIEW_GAP = {"tilt": "view-gap", "edges": "view-gap-edges"}
#: pixels: the small window of the feedback-rate measurement (§6.9)
WINDOW = 40
#: ``--json``'s last line, exactly the issue's keys (issue 14, "Experiment")
SUMMARY_KEYS = ("n", "failures", "verified", "mean_position_error_mm", "max_position_error_mm",
                "mean_orientation_error_deg", "max_gap_mm", "mean_moves", "occluded_starts", "occluded_resolved")
#: looks timed for the processing-bound rate (the median is kept: the machine is shared)
CPU_REPEATS = 7


@dataclass(frozen=True)
class ActiveSetup:
    """One trial as the factory builds it: devices and truth callbacks (scoring only)."""

    devices: Cell
    occluded: Callable[[], tuple[str, ...]]   #: the cameras that see the blocks merged now
    releases: Callable[[], list]              #: sim.active_score.Release each time the fingers opened on a block
    stops: Callable[[], list]                 #: the same each time the hand was stopped holding a block
    score: Callable[[], Any]                  #: sim.active_score.StackScore of the stack now


@dataclass(frozen=True)
class ActiveTrial:
    index: int
    verified: bool
    failure: str | None
    failed_module: str | None
    position_error: float | None      #: mm, the top block's centre from the bottom one's
    orientation_error: float | None   #: degrees modulo 90
    gap: float | None                 #: mm between the blocks when the fingers opened
    stop_gap: float | None            #: mm between them when mate-blocks stopped the hand (before the press)
    goals: tuple[tuple[str, int], ...] = ()
    pick_moves: int | None = None
    occluded: tuple[str, ...] = ()    #: cameras that saw the blocks merged at the start
    resolved: bool | None = None      #: none saw them merged after view-separate (None: not occluded)
    head_moves: dict[str, int] = field(default_factory=dict)
    hz_full: float | None = None
    hz_window: float | None = None
    hz_mating: float | None = None
    sim_s: float = 0.0
    wall_s: float = 0.0
    cpu_s: float = 0.0
    cpu_full_ms: float | None = None     #: CPU of one full-frame look's processing (rendering excluded)
    cpu_window_ms: float | None = None   #: the same for a 40 × 40 window's


def trial_to_json(t: ActiveTrial) -> dict[str, Any]:
    """A trial as JSON data (what a worker sends back and the results database keeps)."""
    d = asdict(t)
    d["goals"] = [list(g) for g in t.goals]
    d["occluded"] = list(t.occluded)
    d["head_moves"] = dict(t.head_moves)
    return d


def trial_from_json(d: Mapping[str, Any]) -> ActiveTrial:
    """The inverse of :func:`trial_to_json`."""
    kw = dict(d)
    kw["goals"] = tuple((str(g), int(m)) for g, m in kw.get("goals", ()))
    kw["occluded"] = tuple(kw.get("occluded", ()))
    kw["head_moves"] = dict(kw.get("head_moves", {}))
    return ActiveTrial(**kw)


@dataclass
class ActiveReport:
    trials: list[ActiveTrial] = field(default_factory=list)
    seed: int = 0
    view_gap: str = "tilt"

    def summary(self) -> dict[str, Any]:
        """``--json``'s last line: exactly :data:`SUMMARY_KEYS` (the rest is in :meth:`figures`)."""
        f = self.figures()
        return {k: f[k] for k in SUMMARY_KEYS}

    def figures(self) -> dict[str, Any]:
        """Every figure of the table: the summary's, the gaps at the visual stop, the rates, the times."""
        done = [t for t in self.trials if t.position_error is not None]
        pos = [t.position_error for t in done if t.position_error is not None]
        yaw = [t.orientation_error for t in done if t.orientation_error is not None]
        gaps = [t.gap for t in self.trials if t.gap is not None]
        stop_gaps = [t.stop_gap for t in self.trials if t.stop_gap is not None]
        moves = [m for t in self.trials for _, m in t.goals]
        occ = [t for t in self.trials if t.occluded]

        def r(v):   # + 0.0: a gap of -0.0004 mm is 0.0, not -0.0
            return round(float(v), 3) + 0.0 if v is not None else None

        def mean(xs):
            xs = [x for x in xs if x is not None]
            return r(np.mean(xs)) if xs else None
        return {"n": len(self.trials), "failures": sum(1 for t in self.trials if t.failure),
                "verified": sum(1 for t in self.trials if t.verified),
                "mean_position_error_mm": mean(pos), "max_position_error_mm": r(max(pos)) if pos else None,
                "mean_orientation_error_deg": mean(yaw),
                "max_gap_mm": r(max(gaps)) if gaps else None, "mean_gap_mm": mean(gaps),
                "max_stop_gap_mm": r(max(stop_gaps)) if stop_gaps else None, "mean_stop_gap_mm": mean(stop_gaps),
                "mean_moves": mean(moves),
                "occluded_starts": len(occ), "occluded_resolved": sum(1 for t in occ if t.resolved),
                "hz_full": mean(t.hz_full for t in self.trials), "hz_window": mean(t.hz_window for t in self.trials),
                "hz_mating": mean(t.hz_mating for t in self.trials),
                "hz_full_processing": _hz(median(t.cpu_full_ms for t in self.trials)),
                "hz_window_processing": _hz(median(t.cpu_window_ms for t in self.trials)),
                "mean_sim_s": mean(t.sim_s for t in self.trials), "mean_wall_s": mean(t.wall_s for t in self.trials),
                "mean_cpu_s": mean(t.cpu_s for t in self.trials),
                "view_gap": self.view_gap, "seed": self.seed}


def median(xs: Iterable[float | None]) -> float | None:
    v = [x for x in xs if x is not None]
    return float(np.median(v)) if v else None


def _hz(ms: float | None) -> float | None:
    return round(1000.0 / ms, 1) if ms else None


def rates(devices: Cell, camera: str = "right") -> tuple[float, float]:
    """(full frames, 40 × 40 windows) per simulated second of one camera, through the clock."""
    cam, clock = devices.cameras[camera], devices.clock
    out = []
    for window in (None, (0, 0, WINDOW, WINDOW)):
        t0 = clock.now
        cam.grab(window=window, colour=True)
        dt = clock.now - t0
        out.append(1.0 / dt if dt > 0 else float("inf"))
    return out[0], out[1]


def processing_ms(devices: Cell, camera: str = "right", repeats: int = CPU_REPEATS) -> tuple[float, float]:
    """CPU ms of one look's image processing, rendering excluded: (a full frame's wood shapes, the gap in a
    40 × 40 window on the middle of the frame's lowest shape), each the median of *repeats* (§6.9's rates were
    processing-bound: this is what bounds ours)."""
    from somass.modules.active.seeing import gap_band, shapes

    cam = devices.cameras[camera]
    full = cam.grab(colour=True)
    found = shapes(full)
    H, W = full.shape[:2]
    x, y = (W // 2, H // 2)
    if found:
        low = max(found, key=lambda s: s.bbox[1] + s.bbox[3])
        x, y = low.bbox[0] + low.bbox[2] // 2, low.bbox[1] + low.bbox[3] // 2
    x0, y0 = int(min(max(x - WINDOW // 2, 0), W - WINDOW)), int(min(max(y - WINDOW // 2, 0), H - WINDOW))
    win = cam.grab(window=(x0, y0, WINDOW, WINDOW), colour=True)

    def cpu(f) -> float:
        times = []
        for _ in range(repeats):
            c0 = time.process_time()
            f()
            times.append(1000.0 * (time.process_time() - c0))
        return float(np.median(times))
    return cpu(lambda: shapes(full)), cpu(lambda: gap_band(win))


def run_one(i: int, setup: ActiveSetup, view_gap: str = "tilt") -> ActiveTrial:
    """One stack: stack-two-blocks' sequence, each step's counts kept, scored from the truth."""
    if view_gap not in VIEW_GAP:
        raise ValueError(f"view_gap must be one of {', '.join(VIEW_GAP)}, not {view_gap!r}")
    ctx = Context(setup.devices)
    clock = setup.devices.clock
    t0, c0, s0 = time.perf_counter(), time.process_time(), clock.now
    occluded = setup.occluded()
    resolved: bool | None = None
    failure = failed = None
    goals: list[tuple[str, int]] = []
    pick_moves = None
    head: dict[str, int] = {}
    hz_mating = None
    try:
        head["view-separate"] = ctx.call("view-separate")
        if occluded:
            resolved = not setup.occluded()
        head["view-facing"] = ctx.call("view-facing")
        box: dict[str, Any] = {}
        ctx.call("choose-block", Ref("b", lambda: box["b"], lambda v: box.__setitem__("b", v)))
        pick_moves = ctx.call("pick", box["b"]).moves
        head["view-closeup"] = ctx.call("view-closeup")
        ctx.call("head-vertical", RISE)
        align = ctx.call("align-blocks")
        goals += align.goals
        head[VIEW_GAP[view_gap]] = ctx.call(VIEW_GAP[view_gap])
        put = ctx.call("hand-put-block-down")
        goals += put.goals
        if put.mate_time > 0:
            hz_mating = put.mate_frames / put.mate_time
    except ModuleFailure as exc:
        failure, failed = str(exc), exc.module
        if occluded and resolved is None and failed == "view-separate":
            resolved = False
    wall, cpu, sim_s = time.perf_counter() - t0, time.process_time() - c0, clock.now - s0
    rel = setup.releases()
    gap = rel[-1].gap if rel else None
    stops = setup.stops()
    stop_gap = stops[-1].gap if stops and rel else None
    s = setup.score()
    placed = rel and failure is None
    hz_full, hz_window = rates(setup.devices)
    cpu_full, cpu_window = processing_ms(setup.devices)
    return ActiveTrial(i, bool(placed and s.verified), failure, failed,
                       s.offset if placed else None, s.yaw if placed else None, gap, stop_gap, tuple(goals), pick_moves,
                       tuple(occluded), resolved, head, hz_full, hz_window, hz_mating, sim_s, wall, cpu,
                       cpu_full, cpu_window)


def run(n: int, make: Callable[[int], ActiveSetup], seed: int = 0, view_gap: str = "tilt",
        progress: Callable[[Iterable[int]], Iterable[int]] = lambda it: it) -> ActiveReport:
    rep = ActiveReport(seed=seed, view_gap=view_gap)
    for i in progress(range(n)):
        rep.trials.append(run_one(i, make(i), view_gap))
    return rep


def seed_trial(make: Callable[[int], ActiveSetup], view_gap: str, index: int) -> dict[str, Any]:
    """Trial *index* as JSON data: what a pool worker computes (``make`` builds trial *index* from its seed)."""
    return trial_to_json(run_one(index, make(index), view_gap))


def command(n: int, seed: int, cell_path: str, view_gap: str, trial: Callable[[dict, int], dict],
            workers: int, db: str | None, echo: Callable[[str], None]) -> ActiveReport:
    """``somass experiment stack-two-blocks``: *n* stacks on the trials machinery (as ``vision-assembly``).

    *trial* is ``somass.cli.active_trial`` (``trial(spec, index)`` -> :func:`trial_to_json` of trial *index*;
    module-level, so a pool worker gets it by reference); *workers* processes run the trials
    (``somass.trials.engine``).  With *db*, each stack is stored as it finishes and a second run with the same
    seed, view-gap and cell resumes, running only the stacks not stored.  Trial *i* depends on ``seed + i``
    alone, so the report is the same with any number of workers (but the wall and CPU times).
    """
    import os

    from somass.trials import engine

    if view_gap not in VIEW_GAP:
        raise CommandError(f"error: --view-gap must be one of {', '.join(VIEW_GAP)}, not {view_gap!r}", 2)
    spec = {"cell": cell_path, "seed": seed, "view_gap": view_gap}
    with stored(db, "stack-two-blocks", {"seed": seed, "view_gap": view_gap}, cell_path) as store:
        trials = {i: trial_from_json(d) for i, d in store.trials(n).items()}
        todo = [i for i in range(n) if i not in trials]
        if db is not None:
            echo(f"stack-two-blocks: {len(trials)} of {n} stacks stored, {len(todo)} to run; db: {os.path.abspath(db)}")

        def on_result(index: int, data: dict) -> None:
            t = trial_from_json(data)
            store.add(index, t.verified, data)
            trials[index] = t
            echo(f"seed {seed + index}: " + ("verified" if t.verified else (t.failure or "not verified")))

        try:
            engine.run(spec, todo, trial, on_result, workers=workers)
        except (engine.TrialCrash, engine.EngineError) as exc:
            raise CommandError(f"error: {exc}", 1) from None
    return ActiveReport([trials[i] for i in range(n)], seed, view_gap)


def rows(rep: ActiveReport) -> list[dict[str, Any]]:
    """``--json``'s lines before the summary: one per stack, then ``{"figures": …, "thesis": …}`` (the table's
    other figures: the gaps at the visual stop, the rates, the times), so the last line keeps the issue's keys."""
    s = rep.figures()
    return trial_rows(rep) + [{"figures": {k: v for k, v in s.items() if k not in SUMMARY_KEYS}, "thesis": THESIS}]


def trial_rows(rep: ActiveReport) -> list[dict[str, Any]]:
    """One row per stack (``--json`` and the CSV)."""
    def r(v, k=3):
        return round(float(v), k) + 0.0 if v is not None else None
    return [{"trial": t.index, "seed": rep.seed + t.index, "verified": t.verified, "failure": t.failure,
             "position_error_mm": r(t.position_error), "orientation_error_deg": r(t.orientation_error),
             "gap_mm": r(t.gap), "stop_gap_mm": r(t.stop_gap), "goals": [list(g) for g in t.goals], "pick_moves": t.pick_moves,
             "occluded": list(t.occluded), "resolved": t.resolved, "head_moves": t.head_moves,
             "hz_mating": r(t.hz_mating, 1), "sim_s": r(t.sim_s, 1), "wall_s": r(t.wall_s, 1),
             "cpu_s": r(t.cpu_s, 1), "cpu_full_ms": r(t.cpu_full_ms), "cpu_window_ms": r(t.cpu_window_ms)}
            for t in rep.trials]


def csv_text(rep: ActiveReport) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    keys = ["trial", "seed", "verified", "position_error_mm", "orientation_error_deg", "gap_mm", "stop_gap_mm",
            "pick_moves",
            "occluded", "resolved", "hz_mating", "sim_s", "wall_s", "cpu_s", "failure"]
    w.writerow(keys + ["goals"])
    for row in trial_rows(rep):
        w.writerow([";".join(row[k]) if k == "occluded" else row[k] for k in keys]
                   + [" ".join(f"{g}:{m}" for g, m in row["goals"])])
    return buf.getvalue()


def table(rep: ActiveReport) -> str:
    """The figures beside §6.9's (the thesis gives no count of stacks, no orientation error, no occlusion)."""
    s = rep.figures()
    n = s["n"]

    def f(v, unit="", k=2):
        return "?" if v is None else f"{v:.{k}f}{unit}"

    def row(label: str, ours: str, thesis: str = "") -> str:
        return f"{label:36}{ours:>26}   {thesis}".rstrip()
    pos = [t.position_error for t in rep.trials if t.position_error is not None]
    walls = [t.wall_s for t in rep.trials]
    pct = f" ({100.0 * s['verified'] / n:.0f} %)" if n else ""
    lines = [f"stack-two-blocks: {n} stacks from seed {s['seed']} (seeds {s['seed']}-{s['seed'] + n - 1}), "
             f"view-gap {s['view_gap']}",
             "",
             row("", "somass", "thesis (§6.9)"),
             row("stacks verified", f"{s['verified']} of {n}{pct}"),
             row("stacking error, mean (max)", f"{f(s['mean_position_error_mm'], ' mm')} "
                 f"({f(s['max_position_error_mm'])})", "1-2 mm"),
             row("  within 1.5 mm / 2 mm", f"{sum(p <= 1.5 for p in pos)} / {sum(p <= 2.0 for p in pos)} "
                 f"of {len(pos)}"),
             row("orientation error, mean", f(s["mean_orientation_error_deg"], "°")),
             row("gap before release, max", f(s["max_gap_mm"], " mm"), "< 1 mm"),
             row("  at the visual stop, mean (max)", f"{f(s['mean_stop_gap_mm'], ' mm')} ({f(s['max_stop_gap_mm'])}), "
                 f"stops {sum(t.stop_gap is not None for t in rep.trials)}"),
             row("moves per goal, mean", f(s["mean_moves"], "", 1), "3-4"),
             row("occluded starts resolved", f"{s['occluded_resolved']} of {s['occluded_starts']}"),
             row("feedback, full 512x512 frame (sim)", f(s["hz_full"], " Hz", 1), "8 Hz (a 200x318 window)"),
             row("feedback, 40x40 window (sim)", f(s["hz_window"], " Hz", 1), "12.5 Hz"),
             row("  mate-blocks' looks, descending", f(s["hz_mating"], " Hz", 1)),
             row("  bound by our processing, full", f(s["hz_full_processing"], " Hz", 0)),
             row("  bound by our processing, 40x40", f(s["hz_window_processing"], " Hz", 0)),
             row("time per stack: sim, wall, CPU", f"{f(s['mean_sim_s'], ' s', 0)}, {f(s['mean_wall_s'], ' s', 1)}, "
                 f"{f(s['mean_cpu_s'], ' s', 1)}"),
             row("  wall, max", f(max(walls) if walls else None, " s", 1)),
             ""]
    by_module: dict[str, list[int]] = {}
    for t in rep.trials:
        if not t.verified:
            by_module.setdefault(t.failed_module or "not verified (placed)", []).append(rep.seed + t.index)
    if by_module:
        lines.append("not verified, by module: " + "; ".join(
            f"{m} {len(v)} ({', '.join(map(str, v))})" for m, v in sorted(by_module.items(), key=lambda kv: -len(kv[1]))))
    for t in rep.trials:
        if t.failure:
            lines.append(f"seed {rep.seed + t.index}: {t.failure}")
    lines.append("The feedback rates are simulated time per grab: the grabber charges the 40 ms frame period times "
                 "the window's share of the frame (at least 1/16) and no processing time, so 25 Hz and 400 Hz; the "
                 "thesis's 8 Hz and 12.5 Hz were bound by its processing (§6.9), and nothing is fitted to them.")
    lines.append("'Bound by our processing' is 1 / the CPU time of one look's image processing on this machine "
                 "(the wood shapes of a full frame; the gap in a 40x40 window), rendering excluded, the median over "
                 "the trials: not simulated time, and it varies with the machine's load.")
    return "\n".join(lines)
