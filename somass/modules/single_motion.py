"""Robot motion routines: the ground modules the single-camera modules move with (thesis §7.7, figure 7-4).

"Almost all ground modules belong to one of two groups: visual routines and
robot motion routines ... Most of the ground modules reflect the capability
of the physical devices" (§7.7).  These are those motions, as thin wrappers
over the devices (``somass.devices``): each *starts* a motion and returns at
once (V+ forward processing, DESIGN §5), except where its name says it waits.
Their specifications are registered in ``somass.modules.single``.
"""
from __future__ import annotations

from somass.geometry import Transform


def hand_move_to(ctx, loc: Transform) -> None:
    """Start a straight-line motion of the hand to *loc*."""
    ctx.cell.hand.move_to(loc)


def hand_move(ctx, dx: float, dy: float, dz: float) -> None:
    """Start a relative translation of the hand (mm, base frame)."""
    ctx.cell.hand.move(dx, dy, dz)


def hand_rotate(ctx, angle: float) -> None:
    """Start a relative rotation of the hand about the vertical (degrees, anticlockwise)."""
    ctx.cell.hand.rotate(angle)


def hand_stop(ctx) -> None:
    """Stop the hand where it is."""
    ctx.cell.hand.stop()


def head_move_to(ctx, name: str) -> None:
    """Start a motion of the camera head to one of its own named locations."""
    ctx.cell.head.move_to(name)


def head_rotate(ctx, pan: float, tilt: float) -> None:
    """Pan and tilt the camera head by (pan, tilt) degrees and wait until it is still (look-and-move, §7.3)."""
    ctx.cell.head.rotate(pan, tilt)
    ctx.cell.head.wait()
