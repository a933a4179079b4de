"""Conkie's triangles (thesis §5.3.1, figure 5-2): the hand's triangle's tip onto the table's, two uncalibrated cameras.

"The variation of the target position is in the area 10×10 cm and the height
of the hand is 20 cm.  It was found that the target was reached within
1.2 mm in every one of a dozen runs, with approximately eight iterations"
(§5.3.1).

This file is the experiment's logic: each trial runs ``align-triangles`` on a
cell the caller (the composition root, ``somass/cli.py``) builds, and reads
the truth only through the callback it is handed (the distance between the
two tips once the module has finished), so the modules under test still see
only devices.  The tip-to-tip error is over the trials that finished; a trial
that failed is counted as a failure with its module's message.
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
from somass.registry import ModuleFailure

#: The thesis's figures (§5.3.1).
THESIS = {"error_mm": "within 1.2 in every run", "iterations": "about 8", "n": 12, "area": "10 x 10 cm",
          "height": "20 cm"}
WITHIN_MM = 1.2      #: the thesis's bound on every run's error


@dataclass(frozen=True)
class TriangleSetup:
    """One trial as the factory builds it: devices, and the truth's callbacks (scoring only)."""

    devices: Cell
    tip_error: Callable[[], tuple[float, float, float]]   #: (distance, horizontal, vertical) mm, hand tip - table tip
    frames: Callable[[], int]                             #: frames grabbed so far, both cameras
    sim_time: Callable[[], float]


@dataclass(frozen=True)
class TriangleTrial:
    index: int
    error_mm: float              #: tip to tip, from the truth, when the module finished (or failed)
    horizontal_mm: float
    vertical_mm: float           #: the hand's tip above (+) or below (-) the table's
    iterations: int = 0          #: "above, then down half" cycles
    moves: int = 0               #: servo moves (not calibrate's)
    calibration_moves: int = 0
    failure: str | None = None
    frames: int = 0
    sim_s: float = 0.0
    wall_s: float = 0.0
    cpu_s: float = 0.0
    errors_px: tuple[float, ...] = ()   #: the image error after each move above


@dataclass
class TriangleReport:
    trials: list[TriangleTrial] = field(default_factory=list)
    seed: int = 0

    def summary(self) -> dict[str, Any]:
        done = [t for t in self.trials if t.failure is None]
        err = [t.error_mm for t in done]

        def r(v):
            return round(float(v), 3) if v is not None else None
        frames = sum(t.frames for t in self.trials)
        sim_s = sum(t.sim_s for t in self.trials)
        return {"n": len(self.trials), "failures": len(self.trials) - len(done),
                "mean_position_error_mm": r(np.mean(err)) if err else None,
                "sd_position_error_mm": r(np.std(err)) if err else None,
                "max_position_error_mm": r(np.max(err)) if err else None,
                "mean_orientation_error_deg": None, "max_orientation_error_deg": None,
                "mean_moves": r(np.mean([t.moves for t in done])) if done else None,
                "mean_iterations": r(np.mean([t.iterations for t in done])) if done else None,
                "max_iterations": max((t.iterations for t in done), default=None),
                "within_1_2_mm": sum(1 for e in err if e <= WITHIN_MM),
                "mean_horizontal_error_mm": r(np.mean([t.horizontal_mm for t in done])) if done else None,
                "mean_vertical_error_mm": r(np.mean([t.vertical_mm for t in done])) if done else None,
                "mean_calibration_moves": r(np.mean([t.calibration_moves for t in done])) if done else None,
                "frames_per_sim_s": r(frames / sim_s) if sim_s > 0 else None,
                "mean_cpu_s": r(np.mean([t.cpu_s for t in self.trials])) if self.trials else None,
                "seed": self.seed}


def run_one(i: int, setup: TriangleSetup) -> TriangleTrial:
    """One trial: ``align-triangles`` from where the cell starts the hand; the tips' distance from the truth."""
    ctx = Context(setup.devices)
    t0, c0, f0, s0 = time.perf_counter(), time.process_time(), setup.frames(), setup.sim_time()
    failure, servo = None, None
    try:
        servo = ctx.call("align-triangles")
    except ModuleFailure as exc:
        failure = str(exc)
    d, h, v = setup.tip_error()
    return TriangleTrial(i, d, h, v, servo.iterations if servo else 0, servo.moves if servo else 0,
                         servo.calibration_moves if servo else 0, failure, setup.frames() - f0,
                         setup.sim_time() - s0, time.perf_counter() - t0, time.process_time() - c0,
                         tuple(servo.errors) if servo else ())


def run(n: int, make: Callable[[int], TriangleSetup], seed: int = 0,
        progress: Callable[[Iterable[int]], Iterable[int]] = lambda it: it) -> TriangleReport:
    rep = TriangleReport(seed=seed)
    for i in progress(range(n)):
        rep.trials.append(run_one(i, make(i)))
    return rep


def rows(rep: TriangleReport) -> list[dict[str, Any]]:
    return [{"trial": t.index, "seed": rep.seed + t.index, "error_mm": round(t.error_mm, 3),
             "horizontal_mm": round(t.horizontal_mm, 3), "vertical_mm": round(t.vertical_mm, 3),
             "iterations": t.iterations, "moves": t.moves, "calibration_moves": t.calibration_moves,
             "errors_px": [round(e, 2) for e in t.errors_px], "failure": t.failure} for t in rep.trials]


def csv_text(rep: TriangleReport) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["trial", "seed", "error_mm", "horizontal_mm", "vertical_mm", "iterations", "moves",
                "calibration_moves", "failure"])
    for t in rep.trials:
        w.writerow([t.index, rep.seed + t.index, round(t.error_mm, 3), round(t.horizontal_mm, 3),
                    round(t.vertical_mm, 3), t.iterations, t.moves, t.calibration_moves, t.failure or ""])
    return buf.getvalue()


def table(rep: TriangleReport) -> str:
    s = rep.summary()
    lines = ["trial   seed  tip error mm  horiz mm  vert mm  iterations  moves  failure"]
    for t in rep.trials:
        lines.append(f"{t.index:5d}  {rep.seed + t.index:5d}  {t.error_mm:12.2f}  {t.horizontal_mm:8.2f}  "
                     f"{t.vertical_mm:7.2f}  {t.iterations:10d}  {t.moves:5d}  {t.failure or ''}")
    lines.append("")
    lines.append(f"{'':28s}{'ours':>12s}   thesis (§5.3.1)")

    def row(label, v, thesis):
        lines.append(f"{label:28s}{('-' if v is None else v):>12}   {thesis}")
    done = s["n"] - s["failures"]
    row("runs finished", f"{done}/{s['n']}", "12/12")
    row("within 1.2 mm", f"{s['within_1_2_mm']}/{s['n']}", "every one of a dozen")
    row("tip error mean mm", s["mean_position_error_mm"], "")
    row("tip error sd mm", s["sd_position_error_mm"], "")
    row("tip error max mm", s["max_position_error_mm"], "1.2")
    row("iterations, mean", s["mean_iterations"], "about 8")
    row("servo moves, mean", s["mean_moves"], "")
    row("calibration moves", s["mean_calibration_moves"], "3")
    row("target area / hand height", "10x10 cm/20 cm", "10x10 cm, 20 cm")
    return "\n".join(lines)
