"""One trial of chapter 5's stacking test, with the truth it is scored by (thesis §5.5, §5.6).

The composition root (``somass/cli.py``) builds a trial here and hands the
experiment (``somass.experiments.stereo_stack``) only devices and callbacks:
where the hand and the block truly were each time the fingers closed on a
block, whether the stack verifies (``sim.score.score_stack``), and the blind
baseline: the same cell (same seed, so the same RTX) sent by its own inverse
kinematics to each block's true pose, given exactly (§5.6).
"""
from __future__ import annotations

import math
from typing import Callable


from sim.cell import SimCell, build
from sim.faults import apply as apply_faults
from sim.score import score_stack
from somass.geometry import Transform

BLOCKS = ("b1", "b2", "b3")
#: mm: a close with the hand's tool point farther than this from every block is find-hand-stereo's, not a grasp
NEAR = 30.0


def _yaw_error(a: float, b: float) -> float:
    return abs((a - b + 45.0) % 90.0 - 45.0)


def record_grasps(sc: SimCell) -> Callable[[], list[tuple[float, float]]]:
    """Wrap the gripper's close to note (position error mm, yaw error deg) of each grasp; returns the reader."""
    w, g = sc.world, sc.devices.gripper
    seen: list[tuple[float, float]] = []
    close = g.close

    def recording_close():
        hx, hy, _ = w.hand_pose.position
        near = min(BLOCKS, key=lambda n: math.hypot(w.parts[n].x - hx, w.parts[n].y - hy))
        p = w.parts[near]
        d = math.hypot(p.x - hx, p.y - hy)
        if d < NEAR and w.held is None and w.hand_pose.position[2] < p.cube:   # down at a block, not looking
            seen.append((d, _yaw_error(w.hand_pose.yaw, p.yaw)))
        close()
    g.close = recording_close
    return lambda: list(seen)


def blind(cell, seed: int, lean: float | None = None) -> list[tuple[float, float]]:
    """The RTX by its kinematics alone: to each block's true pose from view, the errors where it lands."""
    sc = build(cell, seed, cameras=False, lean=lean)
    arm, w = sc.devices.hand, sc.world
    out = []
    for n in BLOCKS:
        p = w.parts[n]
        arm.move_to(sc.locations["view"])
        arm.wait()
        arm.move_to(Transform.xyz_rz(p.x, p.y, 60.0, p.yaw + 90.0))    # above it, then straight down its centre
        arm.wait()
        arm.move_to(Transform.xyz_rz(p.x, p.y, p.cube / 2.0, p.yaw + 90.0))
        arm.wait()
        hx, hy, _ = w.hand_pose.position
        out.append((math.hypot(p.x - hx, p.y - hy), _yaw_error(w.hand_pose.yaw, p.yaw)))
    return out


def trial(cell, seed: int, lean: float | None = None, faults: tuple = ()):
    """(the built cell, grasps reader, verified(), frames(), sim_time(), blind()) for one seed.

    *faults* (``sim.faults.Fault``) are injected into the built cell before the run.
    """
    sc = build(cell, seed, lean=lean)
    apply_faults(sc, faults, seed)
    grasps = record_grasps(sc)
    cams = [sc.devices.cameras[c] for c in ("left", "right")]
    return (sc, grasps, lambda: score_stack(sc.world, BLOCKS, sc.spec.cube).verified,
            lambda: sum(c.grabs for c in cams), lambda: float(sc.world.now),
            lambda: blind(cell, seed, lean))
