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


@dataclass
class StackReport:
    trials: list[StackTrial] = field(default_factory=list)
    seed: int = 0

    def summary(self) -> dict[str, Any]:
        pos = [g[0] for t in self.trials for g in t.grasps]
        yaw = [g[1] for t in self.trials for g in t.grasps]
        moves = [m for t in self.trials for m in t.moves]
        blind = [g[0] for t in self.trials for g in t.blind]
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
               "seed": self.seed}
        if blind:
            out.update({"blind_mean_position_error_mm": r(np.mean(blind)),
                        "blind_max_position_error_mm": r(np.max(blind))})
        return out


def run_one(i: int, setup: StackSetup, blind: bool = False) -> StackTrial:
    """One stack: get-three-blocks-stereo, then pick, hand-move-to-place, put-on for each block."""
    ctx = Context(setup.devices)
    t0, f0, s0 = time.perf_counter(), setup.frames(), setup.sim_time()
    moves: list[int] = []
    failure = None
    try:
        box: dict[str, Any] = {}
        refs = [Ref(n, lambda n=n: box[n], lambda v, n=n: box.__setitem__(n, v)) for n in BLOCKS]
        ctx.call("get-three-blocks-stereo", *refs)
        for level, name in enumerate(BLOCKS):
            servo = ctx.call("pick", box[name])
            moves.append(servo.moves)
            ctx.call("hand-move-to-place", setup.place)
            ctx.call("put-on", level * ctx.cube)
            ctx.call("hand-move-to-place", setup.view)
    except ModuleFailure as exc:
        failure = str(exc)
    wall = time.perf_counter() - t0
    frames, sim_s = setup.frames() - f0, setup.sim_time() - s0
    return StackTrial(i, tuple(setup.grasps()), tuple(moves), failure is None and setup.verified(), failure,
                      tuple(setup.blind()) if blind and setup.blind is not None else (), frames, sim_s, wall)


def run(n: int, make: Callable[[int], StackSetup], seed: int = 0, blind: bool = False,
        progress: Callable[[Iterable[int]], Iterable[int]] = lambda it: it) -> StackReport:
    rep = StackReport(seed=seed)
    for i in progress(range(n)):
        rep.trials.append(run_one(i, make(i), blind))
    return rep


def rows(rep: StackReport) -> list[dict[str, Any]]:
    out = []
    for t in rep.trials:
        d = {"trial": t.index, "verified": t.verified, "failure": t.failure, "moves": list(t.moves),
             "position_error_mm": [round(g[0], 3) for g in t.grasps],
             "orientation_error_deg": [round(g[1], 3) for g in t.grasps]}
        if t.blind:
            d["blind_position_error_mm"] = [round(g[0], 3) for g in t.blind]
        out.append(d)
    return out


def csv_text(rep: StackReport) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["trial", "block", "position_error_mm", "orientation_error_deg", "moves", "blind_position_error_mm",
                "verified", "failure"])
    for t in rep.trials:
        for k in range(max(len(t.grasps), 1)):
            g = t.grasps[k] if k < len(t.grasps) else (None, None)
            b = t.blind[k][0] if k < len(t.blind) else None
            w.writerow([t.index, BLOCKS[k], g[0], g[1], t.moves[k] if k < len(t.moves) else None, b, t.verified,
                        t.failure or ""])
    return buf.getvalue()


def table(rep: StackReport) -> str:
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
    row("moves per pick", s["mean_moves"], "3-4")
    if "blind_mean_position_error_mm" in s:
        row("blind (kinematics) mean mm", s["blind_mean_position_error_mm"], "no better than 3-4")
        row("blind (kinematics) max mm", s["blind_max_position_error_mm"], "")
    row("frames per sim s (2 cams)", s["frames_per_sim_s"], "3 Hz both cameras = 6 frames/s")
    row("frames per wall s", s["frames_per_wall_s"], "")
    return "\n".join(lines)
