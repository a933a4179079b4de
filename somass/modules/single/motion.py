"""Robot motion routines: the ground modules the single-camera modules move with (thesis §7.7, figure 7-4).

"Almost all ground modules belong to one of two groups: visual routines and
robot motion routines ... Most of the ground modules reflect the capability
of the physical devices" (§7.7).  These are those motions, as thin wrappers
over the devices (``somass.devices``): each *starts* a motion and returns at
once (V+ forward processing, docs/architecture.md §5), except where its name says it waits.
"""
from __future__ import annotations

from somass.geometry import Transform
from somass.modules.single.design import FAMILY
from somass.registry import behaviour, param

_MOTION = "§7.7, figure 7-4"


@behaviour("hand-move-to", objective="Start a straight-line motion of the hand to a location.",
           params=(param("loc", "value", doc="Transform, base frame"),), assumptions=("the location is reachable",),
           failures=("the arm refuses the location",), coupling="blind", section=_MOTION, family=FAMILY, level="ground")
def hand_move_to(ctx, loc: Transform) -> None:
    ctx.hand().move_to(loc)


@behaviour("hand-move", objective="Start a relative translation of the hand (mm, base frame).",
           params=(param("dx", "value"), param("dy", "value"), param("dz", "value")),
           failures=("the arm refuses the location",), coupling="blind", section=_MOTION, family=FAMILY, level="ground")
def hand_move(ctx, dx: float, dy: float, dz: float) -> None:
    ctx.hand().move(dx, dy, dz)


@behaviour("hand-rotate", objective="Start a relative rotation of the hand about the vertical (degrees).",
           params=(param("angle", "value"),), coupling="blind", section=_MOTION, family=FAMILY, level="ground")
def hand_rotate(ctx, angle: float) -> None:
    """Anticlockwise seen from above."""
    ctx.hand().rotate(angle)


@behaviour("hand-stop", objective="Stop the hand where it is.", coupling="blind", section=_MOTION, family=FAMILY, level="ground")
def hand_stop(ctx) -> None:
    ctx.hand().stop()


@behaviour("head-move-to", objective="Start a motion of the camera head to one of its own named locations.",
           params=(param("name", "value", doc="the head's location name, e.g. home"),),
           failures=("the head has no such location",), breaks=("T-valid",), coupling="blind", section=_MOTION, family=FAMILY, level="ground")
def head_move_to(ctx, name: str) -> None:
    ctx.head_of().move_to(name)


@behaviour("head-move", objective="Translate the camera along its own axes (x right, y down, z along the line of sight; "
                                 "mm) and wait until it is still.",
           params=(param("dx", "value"), param("dy", "value"), param("dz", "value")),
           breaks=("T-valid",), coupling="blind", section=_MOTION + "; the RTX is an arm (§4.5), so it can carry the camera elsewhere",
           family=FAMILY, level="ground")
def head_move(ctx, dx: float, dy: float, dz: float) -> None:
    """Look-and-move (§7.3): the next picture is taken with the head still."""
    head = ctx.head_of()
    head.move(dx, dy, dz)
    head.wait()


@behaviour("head-rotate", objective="Pan and tilt the camera head and wait until it is still.",
           params=(param("pan", "value"), param("tilt", "value")), breaks=("T-valid",), coupling="blind", section=_MOTION, family=FAMILY, level="ground")
def head_rotate(ctx, pan: float, tilt: float) -> None:
    """Look-and-move (§7.3): the next picture is taken with the head still."""
    head = ctx.head_of()
    head.rotate(pan, tilt)
    head.wait()
