"""The stacking test of chapter 5 (thesis §5.5): pick and stack three blocks with two uncalibrated cameras.

"We performed 10 runs of the task to confirm its reliability and measured the
accuracy of the hand in reaching the block which was 1.2 mm in every run.
The orientation accuracy was within 5 degrees ... The number of iterations
of the hand movement to reach a specified goal was 3-4 moves" (§5.5).

This file is the experiment's logic: each trial runs ``stack-blocks``'s
sequence on a cell the caller (the composition root, ``somass/cli.py``)
builds, and reads the truth only through the callbacks the caller hands it
(where the hand and the block were when the fingers closed; whether the stack
verifies), so the modules under test still see only devices.  ``--blind``
sets beside it the same grasps made by the RTX's own kinematics, the target
given exactly (§5.6: "no better than within 3-4 mm").

``jacobian`` chooses where each pick's J comes from
(:mod:`somass.modules.stereo.jacobian`): ``once`` (one J per pick, §5.3),
``broyden`` (J updated on the run, §9.2) or ``grid`` (Domingo's stored
matrices, §5.7, made by ``calibrate-grid`` before the stack: its moves are
counted as calibration moves).  A series over several leans of the RTX's
column (§7.4) is a :class:`LeanSeries`, one table.  The vision rate is
measured on the devices after the stacks (:func:`vision_rate`): looks per
second of sim and of wall time with one camera and with both (§5.4).
"""
from __future__ import annotations

import csv
import io
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable

import numpy as np

from somass.context import Context
from somass.devices import Cell
from somass.modules.stereo.jacobian import STRATEGIES, Broyden, Grid, Once
from somass.modules.stereo.seeing import white_blobs, wood_blobs
from somass.registry import ModuleFailure, Ref

#: The thesis's figures (§5.5, §5.6).
THESIS = {"grasp_error_mm": "1.2 every run", "orientation_error_deg": "within 5", "moves": "3-4", "n": 10,
          "blind_error_mm": "no better than 3-4", "vision_hz_both": 3.0, "vision_hz_one": 6.0}

BLOCKS = ("b1", "b2", "b3")


@dataclass(frozen=True)
class StackSetup:
    """One trial as the factory builds it: devices, locations, and truth callbacks (scoring only)."""

    devices: Cell
    place: Any
    view: Any
    grasps: Callable[[], list[tuple[float, float]]]   #: (position mm, yaw deg) errors at each close so far
    verified: Callable[[], bool]                      #: does the stack verify (sim.score.score_stack)
    frames: Callable[[], int]                         #: frames grabbed so far, both cameras
    sim_time: Callable[[], float]
    blind: Callable[[], list[tuple[float, float]]] | None = None   #: the kinematic baseline's grasp errors
    grid_lo: Any = None       #: the corners of calibrate-grid's grid (the cell's grid_lo, grid_hi)
    grid_hi: Any = None


@dataclass(frozen=True)
class StackTrial:
    index: int
    grasps: tuple[tuple[float, float], ...]          #: per block: (position error mm, yaw error deg)
    moves: tuple[int, ...]                           #: servo moves per pick
    verified: bool
    failure: str | None = None
    blind: tuple[tuple[float, float], ...] = ()
    frames: int = 0
    sim_s: float = 0.0
    wall_s: float = 0.0
    calibration_moves: tuple[int, ...] = ()          #: calibrate's moves per pick (0 with the grid)
    grid_moves: int = 0                              #: calibrate-grid's moves before the stack
    pick_wall_s: tuple[float, ...] = ()              #: wall seconds of each pick
    pick_cpu_s: tuple[float, ...] = ()               #: CPU seconds of each pick (this process; load-proof)


@dataclass(frozen=True)
class VisionRate:
    """Looks per second (a look: grab, then find the white and the wooden blobs), sim and wall time (§5.4)."""

    one_sim_hz: float
    one_wall_hz: float
    both_sim_hz: float
    both_wall_hz: float


@dataclass
class StackReport:
    trials: list[StackTrial] = field(default_factory=list)
    seed: int = 0
    jacobian: str = "broyden"
    fault: str | None = None
    lean: float | None = None
    vision: VisionRate | None = None

    def summary(self) -> dict[str, Any]:
        pos = [g[0] for t in self.trials for g in t.grasps]
        yaw = [g[1] for t in self.trials for g in t.grasps]
        moves = [m for t in self.trials for m in t.moves]
        blind = [g[0] for t in self.trials for g in t.blind]
        cal = [m for t in self.trials for m in t.calibration_moves]
        walls = [w for t in self.trials for w in t.pick_wall_s]
        cpus = [c for t in self.trials for c in t.pick_cpu_s]
        frames = sum(t.frames for t in self.trials)
        sim_s = sum(t.sim_s for t in self.trials)
        wall_s = sum(t.wall_s for t in self.trials)

        def r(v):
            return round(float(v), 3) if v is not None else None
        out = {"n": len(self.trials), "failures": sum(1 for t in self.trials if t.failure),
               "grasps": len(pos),
               "mean_position_error_mm": r(np.mean(pos)) if pos else None,
               "sd_position_error_mm": r(np.std(pos)) if pos else None,
               "max_position_error_mm": r(np.max(pos)) if pos else None,
               "mean_orientation_error_deg": r(np.mean(yaw)) if yaw else None,
               "max_orientation_error_deg": r(np.max(yaw)) if yaw else None,
               "mean_moves": r(np.mean(moves)) if moves else None,
               "verified": sum(1 for t in self.trials if t.verified),
               "frames_per_sim_s": r(frames / sim_s) if sim_s > 0 else None,
               "frames_per_wall_s": r(frames / wall_s) if wall_s > 0 else None,
               "seed": self.seed, "jacobian": self.jacobian, "fault": self.fault, "lean": self.lean,
               "mean_calibration_moves_per_pick": r(np.mean(cal)) if cal else None,
               "grid_calibration_moves": r(np.mean([t.grid_moves for t in self.trials])) if self.trials else None,
               "mean_pick_wall_s": r(np.mean(walls)) if walls else None,
               "max_pick_wall_s": r(np.max(walls)) if walls else None,
               "mean_pick_cpu_s": r(np.mean(cpus)) if cpus else None,
               "max_pick_cpu_s": r(np.max(cpus)) if cpus else None}
        if self.vision is not None:
            v = self.vision
            out.update({"vision_hz_one_camera_sim": r(v.one_sim_hz), "vision_hz_one_camera_wall": r(v.one_wall_hz),
                        "vision_hz_both_sim": r(v.both_sim_hz), "vision_hz_both_wall": r(v.both_wall_hz)})
        if blind:
            out.update({"blind_mean_position_error_mm": r(np.mean(blind)),
                        "blind_max_position_error_mm": r(np.max(blind))})
        return out


def strategy(name: str):
    """The J strategy named *name* for picks that calibrate (once, broyden); grid needs its store first."""
    if name == "once":
        return Once()
    if name == "broyden":
        return Broyden()
    raise ValueError(f"no J strategy {name!r} without a grid (choose one of {', '.join(STRATEGIES)})")


def run_one(i: int, setup: StackSetup, blind: bool = False, jacobian: str = "broyden") -> StackTrial:
    """One stack: get-three-blocks-stereo, then pick, hand-move-to-place, put-on for each block.

    With ``jacobian="grid"`` the stack starts with ``calibrate-grid`` over the cell's grid.
    """
    ctx = Context(setup.devices)
    t0, f0, s0 = time.perf_counter(), setup.frames(), setup.sim_time()
    moves: list[int] = []
    cal: list[int] = []
    walls: list[float] = []
    cpus: list[float] = []
    grid_moves = 0
    failure = None
    try:
        if jacobian == "grid":
            store: dict[str, Any] = {}
            ctx.call("calibrate-grid", setup.grid_lo, setup.grid_hi,
                     Ref("grid", lambda: store["grid"], lambda v: store.__setitem__("grid", v)))
            grid_moves = store["grid"].moves
            ctx.call("hand-move-to-place", setup.view)
            how: Any = Grid(store["grid"])
        else:
            how = strategy(jacobian)
        box: dict[str, Any] = {}
        refs = [Ref(n, lambda n=n: box[n], lambda v, n=n: box.__setitem__(n, v)) for n in BLOCKS]
        ctx.call("get-three-blocks-stereo", *refs)
        for level, name in enumerate(BLOCKS):
            w0, c0 = time.perf_counter(), time.process_time()
            servo = ctx.call("pick-using", box[name], how)
            walls.append(time.perf_counter() - w0)
            cpus.append(time.process_time() - c0)
            moves.append(servo.moves)
            cal.append(servo.calibration_moves)
            ctx.call("hand-move-to-place", setup.place)
            ctx.call("put-on", level * ctx.cube)
            ctx.call("hand-move-to-place", setup.view)
    except ModuleFailure as exc:
        failure = str(exc)
    wall = time.perf_counter() - t0
    frames, sim_s = setup.frames() - f0, setup.sim_time() - s0
    return StackTrial(i, tuple(setup.grasps()), tuple(moves), failure is None and setup.verified(), failure,
                      tuple(setup.blind()) if blind and setup.blind is not None else (), frames, sim_s, wall,
                      tuple(cal), grid_moves, tuple(walls), tuple(cpus))


def vision_rate(devices: Cell, looks: int = 10) -> VisionRate:
    """Looks per second with one camera (left) and with both: grab a colour frame, find white and wooden blobs."""
    clock = devices.clock

    def measure(cams) -> tuple[float, float]:
        s0, w0 = clock.now, time.perf_counter()
        for _ in range(looks):
            for c in cams:
                frame = devices.cameras[c].grab(colour=True)
                white_blobs(frame)
                wood_blobs(frame)
        ds, dw = clock.now - s0, time.perf_counter() - w0
        return (looks / ds if ds > 0 else float("inf")), (looks / dw if dw > 0 else float("inf"))
    one = measure(("left",))
    both = measure(("left", "right"))
    return VisionRate(one[0], one[1], both[0], both[1])


def run(n: int, make: Callable[[int], StackSetup], seed: int = 0, blind: bool = False,
        progress: Callable[[Iterable[int]], Iterable[int]] = lambda it: it, jacobian: str = "broyden",
        fault: str | None = None, lean: float | None = None) -> StackReport:
    if jacobian not in STRATEGIES:
        raise ValueError(f"no J strategy {jacobian!r} (choose one of {', '.join(STRATEGIES)})")
    rep = StackReport(seed=seed, jacobian=jacobian, fault=fault, lean=lean)
    last = None
    for i in progress(range(n)):
        last = make(i)
        rep.trials.append(run_one(i, last, blind, jacobian))
    if last is not None:
        rep.vision = vision_rate(last.devices)
    return rep


@dataclass
class LeanSeries:
    """The same stacks at several leans of the RTX's column (§7.4: "within about ±10 degrees")."""

    reports: dict[float, StackReport] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        out = {}
        for k in ("n", "failures", "verified"):
            out[k] = sum(r.summary()[k] for r in self.reports.values())
        out["by_lean"] = {f"{lean:g}": r.summary() for lean, r in self.reports.items()}
        return out


def rows(rep) -> list[dict[str, Any]]:
    if isinstance(rep, LeanSeries):
        return [{"lean": lean, **d} for lean, r in rep.reports.items() for d in rows(r)]
    out = []
    for t in rep.trials:
        d = {"trial": t.index, "verified": t.verified, "failure": t.failure, "moves": list(t.moves),
             "position_error_mm": [round(g[0], 3) for g in t.grasps],
             "orientation_error_deg": [round(g[1], 3) for g in t.grasps]}
        d["calibration_moves"] = list(t.calibration_moves)
        d["grid_calibration_moves"] = t.grid_moves
        d["pick_wall_s"] = [round(w, 3) for w in t.pick_wall_s]
        d["pick_cpu_s"] = [round(c, 3) for c in t.pick_cpu_s]
        if t.blind:
            d["blind_position_error_mm"] = [round(g[0], 3) for g in t.blind]
        out.append(d)
    return out


def csv_text(rep) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["lean", "jacobian", "trial", "block", "position_error_mm", "orientation_error_deg", "moves",
                "calibration_moves", "blind_position_error_mm", "verified", "failure"])
    series = rep.reports if isinstance(rep, LeanSeries) else {rep.lean: rep}
    for lean, r in series.items():
        for t in r.trials:
            for k in range(max(len(t.grasps), 1)):
                g = t.grasps[k] if k < len(t.grasps) else (None, None)
                b = t.blind[k][0] if k < len(t.blind) else None
                w.writerow([lean, r.jacobian, t.index, BLOCKS[k], g[0], g[1], t.moves[k] if k < len(t.moves) else None,
                            t.calibration_moves[k] if k < len(t.calibration_moves) else None, b, t.verified,
                            t.failure or ""])
    return buf.getvalue()


def lean_table(series: LeanSeries) -> str:
    """Success and accuracy against the lean, one row per lean, beside §7.4's "within about ±10 degrees"."""
    lines = [f"{'lean deg':>8s}  {'verified':>9s}  {'grasp mean':>10s}  {'grasp max':>9s}  {'yaw mean':>8s}  "
             f"{'moves':>5s}  failures (thesis §7.4: works within about ±10°)"]
    for lean, r in series.reports.items():
        s = r.summary()

        def f(v, spec=".2f"):
            return "-" if v is None else format(v, spec)
        fails = sorted({(t.failure or "").split(":")[0] for t in r.trials if t.failure})
        lines.append(f"{lean:8g}  {s['verified']:>4d}/{s['n']:<4d}  {f(s['mean_position_error_mm']):>10s}  "
                     f"{f(s['max_position_error_mm']):>9s}  {f(s['mean_orientation_error_deg'], '.1f'):>8s}  "
                     f"{f(s['mean_moves'], '.1f'):>5s}  {s['failures']} {' '.join(fails)}")
    return "\n".join(lines)


def table(rep) -> str:
    if isinstance(rep, LeanSeries):
        return lean_table(rep)
    s = rep.summary()
    lines = ["trial  verified  grasp mm (b1 b2 b3)      yaw deg (b1 b2 b3)    moves     failure"]
    for t in rep.trials:
        g = " ".join(f"{x[0]:5.2f}" for x in t.grasps)
        y = " ".join(f"{x[1]:5.1f}" for x in t.grasps)
        lines.append(f"{t.index:5d}  {'yes' if t.verified else 'no':8s}  {g:23s}  {y:20s}  "
                     f"{','.join(map(str, t.moves)):8s}  {t.failure or ''}")
    lines.append("")
    lines.append(f"{'':28s}{'ours':>12s}   thesis (§5.5, §5.6)")

    def row(label, v, thesis):
        lines.append(f"{label:28s}{('-' if v is None else v):>12}   {thesis}")
    row("stacks verified", f"{s['verified']}/{s['n']}", "10/10")
    row("grasp error mean mm", s["mean_position_error_mm"], "1.2 in every run")
    row("grasp error sd mm", s["sd_position_error_mm"], "")
    row("grasp error max mm", s["max_position_error_mm"], "1.2")
    row("orientation mean deg", s["mean_orientation_error_deg"], "within 5")
    row("orientation max deg", s["max_orientation_error_deg"], "5")
    row("J strategy", rep.jacobian, "once per pick (§5.3); Domingo's grid (§5.7)")
    if rep.fault:
        row("fault", rep.fault, "")
    row("moves per pick", s["mean_moves"], "3-4")
    row("calibration moves per pick", s["mean_calibration_moves_per_pick"], "3")
    if rep.jacobian == "grid":
        row("grid calibration moves", s["grid_calibration_moves"], "528 matrices (25x50x35 cm, 5 cm)")
    row("pick wall s, mean / max", f"{s['mean_pick_wall_s']}/{s['max_pick_wall_s']}", "(goal: 2 s)")
    row("pick CPU s, mean / max", f"{s['mean_pick_cpu_s']}/{s['max_pick_cpu_s']}", "")
    if "blind_mean_position_error_mm" in s:
        row("blind (kinematics) mean mm", s["blind_mean_position_error_mm"], "no better than 3-4")
        row("blind (kinematics) max mm", s["blind_max_position_error_mm"], "")
    row("frames per sim s in stacks", s["frames_per_sim_s"], "(both cameras, the arm moving between looks)")
    row("frames per wall s in stacks", s["frames_per_wall_s"], "")
    if rep.vision is not None:
        v = s
        row("looks/s one camera sim|wall", f"{v['vision_hz_one_camera_sim']}|{v['vision_hz_one_camera_wall']}",
            "6 Hz (§5.4)")
        row("looks/s both cameras sim|wall", f"{v['vision_hz_both_sim']}|{v['vision_hz_both_wall']}", "3 Hz (§5.4)")
    return "\n".join(lines)
