"""Scoring chapter 6's stack of two blocks from the truth (thesis §6.9): offset, yaw, the gap before release.

"The accuracy in stacking the blocks is 1-2 mm.  When mating the blocks,
the final gap is less than 1 mm before the hand releases the block from its
grip" (§6.9).  Three measurements, all read from the simulated world, so
they live here and no module sees them:

* the **gap before release**: each time the fingers open on a held block, the
  distance from its bottom to the top of the other block (negative: pressed
  into it, which the force-limited z does not allow); and the same each time
  the hand is stopped holding it (``mate-blocks``' visual stop, before
  ``hand-put-block-down``'s short press);
* the **stacking error**: the top block's centre from the bottom one's,
  horizontally, and its yaw from it modulo 90° (a cube), once the stack is
  at rest; it verifies by :func:`sim.score.score_stack` (the top one resting
  on the bottom one, within its tolerances);
* **occluded starts**: whether a camera saw the blocks merged at the start,
  and whether none did once ``view-separate`` was done
  (:func:`sim.active_truth.occluded_cameras`).

The composition root (``somass/cli.py``) builds a trial with :func:`trial`
and hands the experiment (``somass.experiments.stack_two_blocks``) only the
devices and these callbacks.  ``somass run`` on the active cell gets the two
gaps through :func:`run_measures` (``sim/session.py``), for the user's
summary, its ``--json`` and ``--report``: the run is "scored from the truth:
the top block's offset and yaw over the bottom one, and the gap just before
release" (issue 14).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from sim.active_truth import occluded_cameras
from sim.cell import SimCell, build
from sim.score import score_stack

BLOCKS = ("b1", "b2")


@dataclass(frozen=True)
class Release:
    """The held block against the other when the fingers opened (mm, degrees)."""

    gap: float
    offset: float
    yaw: float


@dataclass(frozen=True)
class StackScore:
    """The finished stack: which is on which, the top one's offset and yaw from the bottom one, verified."""

    bottom: str
    top: str
    offset: float
    yaw: float
    verified: bool
    reasons: tuple[str, ...]

    def as_dict(self) -> dict:
        return {"bottom": self.bottom, "top": self.top, "offset_mm": round(self.offset, 3),
                "yaw_deg": round(self.yaw, 3), "verified": self.verified, "reasons": list(self.reasons)}


def _yaw_error(a: float, b: float) -> float:
    return abs((a - b + 45.0) % 90.0 - 45.0)


def against(world, held: str) -> Release:
    """The held block *held* against the other block now."""
    other = next(n for n in BLOCKS if n != held)
    h, o = world.part_pose(held), world.part_pose(other)
    hp, op = world.parts[held], world.parts[other]
    gap = (h.position[2] - hp.cube / 2.0) - (o.position[2] + op.cube / 2.0)
    off = math.hypot(h.position[0] - o.position[0], h.position[1] - o.position[1])
    return Release(float(gap), float(off), _yaw_error(float(h.yaw), float(o.yaw)))


def record_releases(sc: SimCell) -> Callable[[], list[Release]]:
    """Wrap the gripper's open to note each release of a held block; returns the reader of the notes."""
    w, g = sc.world, sc.devices.gripper
    seen: list[Release] = []
    opening = g.open

    def recording_open():
        if w.held in BLOCKS:
            seen.append(against(w, w.held))
        opening()
    setattr(g, "open", recording_open)
    return lambda: list(seen)


def record_stops(sc: SimCell) -> Callable[[], list[Release]]:
    """Wrap the arm's stop to note the held block against the other each time the hand is stopped holding it
    (``mate-blocks`` stops the hand when it sees the gap closed: the visual stop, before any press)."""
    w, arm = sc.world, sc.devices.hand
    seen: list[Release] = []
    stopping = arm.stop

    def recording_stop():
        stopping()
        if w.held in BLOCKS:
            seen.append(against(w, w.held))
    setattr(arm, "stop", recording_stop)
    return lambda: list(seen)


def stack_score(world, cube: float) -> StackScore:
    """The two blocks as a stack, the higher one on the lower one (whichever the run picked)."""
    bottom, top = sorted(BLOCKS, key=lambda n: world.part_pose(n).position[2])
    s = score_stack(world, (bottom, top), cube)
    t = s.parts[top]
    return StackScore(bottom, top, float(t.position_error), float(t.yaw_error), bool(s.verified), tuple(s.reasons))


@dataclass
class ActiveTrial:
    """One seed's cell and the truth callbacks the experiment reads (scoring only)."""

    cell: SimCell
    releases: Callable[[], list[Release]]
    stops: Callable[[], list[Release]]

    @property
    def devices(self):
        return self.cell.devices

    def occluded(self) -> tuple[str, ...]:
        """The cameras that see the two blocks merged now."""
        return occluded_cameras(self.cell)

    def score(self) -> StackScore:
        return stack_score(self.cell.world, self.cell.spec.cube)

    def sim_time(self) -> float:
        return float(self.cell.world.now)


def run_measures(sc: SimCell) -> Callable[[], dict[str, float | None]] | None:
    """On a cell with both blocks and the moving stereo head (chapter 6's), record every release and visual stop
    of a held block and return the reader of the gaps (mm, None if there was none): the last release's, and the
    last stop's before it, and once released the stack's offset and yaw (the higher block over the lower,
    whichever the run picked: the plan's target names one order) (None when mate-blocks did not stop the hand by sight: the block below stopped the
    force-limited descent first); on any other cell install nothing and return None."""
    if not all(n in sc.world.parts for n in BLOCKS) or "adept" not in sc.devices.heads:
        return None
    releases, stops = record_releases(sc), record_stops(sc)

    def gaps() -> dict[str, float | None]:
        rel, st = releases(), stops()
        # + 0.0: a gap of -0.0004 mm is printed 0.00, not -0.00
        out = {"gap_before_release_mm": round(rel[-1].gap, 3) + 0.0 if rel else None,
               "gap_at_visual_stop_mm": round(st[-1].gap, 3) + 0.0 if rel and st else None,
               "stack_offset_mm": None, "stack_yaw_deg": None}
        if rel and sc.world.held is None:   # released: the higher block over the lower, whichever was picked
            s = stack_score(sc.world, sc.spec.cube)
            out.update(stack_offset_mm=round(s.offset, 3) + 0.0, stack_yaw_deg=round(s.yaw, 3) + 0.0)
        return out
    return gaps


def trial(cell, seed: int) -> ActiveTrial:
    """Build the cell *cell* for *seed* with the release recorder on its gripper."""
    sc = build(cell, seed)
    return ActiveTrial(sc, record_releases(sc), record_stops(sc))
