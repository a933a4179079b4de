"""The accuracy test of ``reach`` (thesis §4.7, figure 4-14).

"We performed the part acquisition 14 times (7 different parts on 14
different places) and recorded the actual positions of the parts and the
positions that the hand arrived at before picking up the parts ... The mean
error and the standard deviation in reaching the position and orientation of
the part are 2.10 mm, 0.91 mm, 2.02 degrees and 1.41 degrees respectively.
Under these conditions, it took 3 to 5 moves on average for the hand to reach
an approach point with the required accuracy of 2 mm" (§4.7).

This file is the experiment's logic: run ``reach`` on a series of trials,
score each against the truth, and summarise.  It never builds a cell: the
caller (the composition root, ``somass/cli.py``) passes a factory that does,
with the camera drawn from §4.7's ranges, and a scoring callback that reads
the truth.  So the modules under test still see only devices.
"""
from __future__ import annotations

import csv
import io
import math
from dataclasses import asdict, dataclass, field
from typing import Any, Callable, Iterable, Mapping

import numpy as np

from somass.context import Context
from somass.devices import Cell
from somass.geometry import Transform
from somass.registry import ModuleFailure

#: The thesis's figures (§4.7, figure 4-14).  Its sds are population sds (numpy's ddof=0).
THESIS = {"mean_position_error_mm": 2.10, "sd_position_error_mm": 0.91,
          "mean_orientation_error_deg": 2.02, "sd_orientation_error_deg": 1.41,
          "moves": "3-5", "n": 14, "failures": 0}


@dataclass(frozen=True)
class TrialSetup:
    """One trial as the factory builds it: the devices, the part, its nominal location, and the truth."""

    devices: Cell
    part: str
    nominal: Transform
    truth: Callable[[], tuple[float, float, float]]     #: (x, y, yaw) of the part now: scoring only
    placement: Mapping[str, float] = field(default_factory=dict)   #: what was drawn (for the table)
    frames: Callable[[], int] | None = None               #: frames the camera grabbed so far


@dataclass(frozen=True)
class Trial:
    """One row of the table (figure 4-14, plus what we counted)."""

    index: int
    part: str
    actual: tuple[float, float, float]
    reached: tuple[float, float, float] | None
    moves: int = 0
    first_moves: int = 0
    moves_to_2mm: int = 0
    frames: int = 0
    sim_time: float = 0.0
    failure: str | None = None
    placement: Mapping[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.reached is not None

    @property
    def dx(self) -> float:
        return self.actual[0] - self.reached[0] if self.reached else math.nan

    @property
    def dy(self) -> float:
        return self.actual[1] - self.reached[1] if self.reached else math.nan

    @property
    def dr(self) -> float:
        """Rotation error, degrees; a cube's faces repeat every 90°."""
        if not self.reached:
            return math.nan
        return (self.actual[2] - self.reached[2] + 45.0) % 90.0 - 45.0

    @property
    def position_error(self) -> float:
        return math.hypot(self.dx, self.dy)


@dataclass(frozen=True)
class Report:
    trials: tuple[Trial, ...]
    seed: int
    max_rotation: float

    @property
    def good(self) -> list[Trial]:
        return [t for t in self.trials if t.ok]

    def summary(self) -> dict[str, Any]:
        g = self.good
        pe = np.array([t.position_error for t in g]) if g else np.array([math.nan])
        re = np.array([abs(t.dr) for t in g]) if g else np.array([math.nan])
        mv = np.array([t.first_moves for t in g]) if g else np.array([math.nan])
        m2 = np.array([t.moves_to_2mm for t in g]) if g else np.array([math.nan])
        mt = np.array([t.moves for t in g]) if g else np.array([math.nan])
        fr = np.array([t.frames for t in g]) if g else np.array([math.nan])
        return {
            "mean_position_error_mm": round(float(pe.mean()), 3),
            "sd_position_error_mm": round(float(pe.std()), 3),
            "mean_orientation_error_deg": round(float(re.mean()), 3),
            "sd_orientation_error_deg": round(float(re.std()), 3),
            "max_position_error_mm": round(float(pe.max()), 3),
            "max_orientation_error_deg": round(float(re.max()), 3),
            "mean_moves": round(float(mv.mean()), 3),
            "mean_moves_to_2mm": round(float(m2.mean()), 3),
            "mean_moves_total": round(float(mt.mean()), 3),
            "mean_frames": round(float(fr.mean()), 1),
            "n": len(self.trials),
            "failures": len(self.trials) - len(g),
            "seed": self.seed,
            "max_rotation_deg": self.max_rotation,
        }


def run_trial(index: int, setup: TrialSetup) -> Trial:
    """Run ``reach`` once on *setup* and score it."""
    from somass.modules.single.reach import reach_run

    ctx = Context(setup.devices)
    actual = setup.truth()
    t0 = setup.devices.clock.now
    try:
        r = reach_run(ctx, setup.nominal)
    except ModuleFailure as exc:
        return Trial(index, setup.part, actual, None, failure=str(exc), placement=dict(setup.placement),
                     frames=setup.frames() if setup.frames else 0, sim_time=setup.devices.clock.now - t0)
    actual = setup.truth()          # where the part is now (reach does not touch it)
    return Trial(index, setup.part, actual, (r.x, r.y, r.yaw), r.moves, r.first_moves, r.moves_to_2mm,
                 setup.frames() if setup.frames else 0, setup.devices.clock.now - t0, None, dict(setup.placement))


def trial_to_json(t: Trial) -> dict[str, Any]:
    """A trial as JSON data (what a worker sends back and the results database keeps)."""
    d = asdict(t)
    d["actual"] = list(t.actual)
    d["reached"] = list(t.reached) if t.reached is not None else None
    d["placement"] = dict(t.placement)
    return d


def trial_from_json(d: Mapping[str, Any]) -> Trial:
    """The inverse of :func:`trial_to_json`."""
    kw = dict(d)
    kw["actual"] = tuple(kw["actual"])
    kw["reached"] = tuple(kw["reached"]) if kw.get("reached") is not None else None
    return Trial(**kw)


def run(n: int, make: Callable[[int], TrialSetup], seed: int = 0, max_rotation: float = 15.0,
        progress: Callable[[Iterable[int]], Iterable[int]] | None = None) -> Report:
    """Run *n* trials; ``make(i)`` builds trial *i* (its own seeded cell)."""
    indices: Iterable[int] = range(n)
    if progress is not None:
        indices = progress(indices)
    trials = [run_trial(i, make(i)) for i in indices]
    return Report(tuple(trials), seed, max_rotation)


COLUMNS = ("trial", "part", "x", "y", "r", "reach_x", "reach_y", "reach_r", "dx", "dy", "dr", "error_mm",
           "moves", "moves_to_2mm", "frames", "distance", "pitch", "yaw", "failure")


def rows(report: Report) -> list[dict[str, Any]]:
    out = []
    for t in report.trials:
        r = t.reached or (math.nan, math.nan, math.nan)
        out.append({
            "trial": t.index, "part": t.part,
            "x": round(t.actual[0], 2), "y": round(t.actual[1], 2), "r": round(t.actual[2], 2),
            "reach_x": round(r[0], 2), "reach_y": round(r[1], 2), "reach_r": round(r[2], 2),
            "dx": round(t.dx, 2), "dy": round(t.dy, 2), "dr": round(t.dr, 2),
            "error_mm": round(t.position_error, 2),
            "moves": t.first_moves, "moves_to_2mm": t.moves_to_2mm, "frames": t.frames,
            "distance": round(t.placement.get("distance", math.nan), 1),
            "pitch": round(t.placement.get("pitch", math.nan), 1),
            "yaw": round(t.placement.get("yaw", math.nan), 1),
            "failure": t.failure or "",
        })
    return out


def table(report: Report) -> str:
    """The table of figure 4-14 (actual, reached, errors) with our counts, then the summary beside the thesis's."""
    head = (f"{'#':>3} {'part':4} {'x mm':>8} {'y mm':>8} {'r deg':>7} | {'x mm':>8} {'y mm':>8} {'r deg':>7} | "
            f"{'dx mm':>6} {'dy mm':>6} {'dr deg':>6} | {'moves':>5} {'cam mm':>6} {'pitch':>5} {'yaw':>5}")
    lines = [f"{'':17}actual positions{'':11}reaching positions{'':10}errors", head, "-" * len(head)]
    for row in rows(report):
        if row["failure"]:
            lines.append(f"{row['trial']:>3} {row['part']:4} {row['x']:8.2f} {row['y']:8.2f} {row['r']:7.2f} | "
                         f"FAILED: {row['failure']}")
            continue
        lines.append(f"{row['trial']:>3} {row['part']:4} {row['x']:8.2f} {row['y']:8.2f} {row['r']:7.2f} | "
                     f"{row['reach_x']:8.2f} {row['reach_y']:8.2f} {row['reach_r']:7.2f} | "
                     f"{row['dx']:6.2f} {row['dy']:6.2f} {row['dr']:6.2f} | {row['moves']:5d} "
                     f"{row['distance']:6.0f} {row['pitch']:5.1f} {row['yaw']:5.1f}")
    s = report.summary()
    lines += ["", f"{'':34}{'ours':>10}  {'thesis (§4.7)':>14}",
              f"{'mean position error (mm)':34}{s['mean_position_error_mm']:10.2f}  {THESIS['mean_position_error_mm']:14.2f}",
              f"{'sd position error (mm)':34}{s['sd_position_error_mm']:10.2f}  {THESIS['sd_position_error_mm']:14.2f}",
              f"{'mean orientation error (deg)':34}{s['mean_orientation_error_deg']:10.2f}  {THESIS['mean_orientation_error_deg']:14.2f}",
              f"{'sd orientation error (deg)':34}{s['sd_orientation_error_deg']:10.2f}  {THESIS['sd_orientation_error_deg']:14.2f}",
              f"{'moves of the first hand-move-above':34}{s['mean_moves']:10.2f}  {THESIS['moves']:>14}",
              f"{'moves until within 2 mm':34}{s['mean_moves_to_2mm']:10.2f}  {'':>14}",
              f"{'trials':34}{s['n']:10d}  {THESIS['n']:14d}",
              f"{'failures':34}{s['failures']:10d}  {THESIS['failures']:14d}",
              f"(seed {s['seed']}, parts rotated up to ±{s['max_rotation_deg']:g}°, "
              f"mean {s['mean_frames']:.0f} frames per reach; sds are population sds, as the thesis's)"]
    return "\n".join(lines)


def csv_text(report: Report) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(COLUMNS))
    w.writeheader()
    for row in rows(report):
        w.writerow(row)
    return buf.getvalue()
