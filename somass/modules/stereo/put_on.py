"""Stacking by dead reckoning: ``hand-move-to-place`` and ``put-on`` (thesis §5.3.2, §7.4, appendix A).

"To stack blocks, we place them in a known place with the same orientation
(hand-move-to and put-on).  This is done using predefined heights"
(§5.3.2): the gap between the blocks cannot be seen from 20° above, the held
block's centroid is biased by the hand, and a blind move scaled by J
overshoots.  So both moves are the arm controller's own, by its kinematics.
Chapter 4's ``hand-move-to`` is a ground motion taking an internal value;
the plan-level blind move to a predefined place has the longer name
(§7.1: a longer name marks a variant).
"""
from __future__ import annotations

from somass.modules.stereo.design import FAMILY
from somass.registry import ModuleFailure, behaviour, param

PRESS = 3.0       #: mm the descent aims below the support: the force-limited z stops it on contact
RETREAT = 60.0    #: mm the hand rises after letting go


@behaviour(
    "hand-move-to-place",
    objective="Move the hand to a predefined location by the arm controller's own kinematics (blind).",
    params=(param("loc", "transform", "in", "the predefined location (place)"),),
    assumptions=("the location is reachable and the way there is clear at its height",),
    failures=("the arm refuses the location",),
    knows=("location: loc, predefined",), senses=("arm-position",), coupling="blind",
    section="§5.3.2, §7.4, appendix A", family=FAMILY,
)
def hand_move_to_place(ctx, loc):
    arm = ctx.hand()
    try:
        arm.move_to(loc)
    except ValueError as exc:
        raise ModuleFailure("hand-move-to-place", str(exc)) from None
    arm.wait()


@behaviour(
    "put-on",
    objective="Put the held block down by dead reckoning: lower it until its bottom is h above the table "
              "(or it is stopped by what is below), open the fingers, move up.",
    params=(param("h", "real", "in", "the predefined height of the support's top, mm (0: the table; "
                                     "a cube: on one block)"),),
    assumptions=("the hand is above the place (hand-move-to-place)",
                 "the block is held at its middle, as pick grasps it", "the arm's kinematics is good to a few mm"),
    failures=("the hand holds no block",),
    requires=("part-in-hand",), ensures=("hand-empty",), breaks=("part-in-hand",),
    knows=("height: h, predefined (table, block1, block2 of §7.4)", "size: the cube, from the cell"),
    senses=("finger-sensor", "z-force", "arm-position"), coupling="blind",
    section="§5.3.2, §7.4, appendix A", family=FAMILY,
)
def put_on(ctx, h):
    arm, g = ctx.hand(), ctx.gripper()
    if not g.holding:
        raise ModuleFailure("put-on", "the hand holds no block")
    z = arm.here().position[2]
    goal = float(h) + ctx.cube / 2.0 - PRESS
    if goal < z:
        arm.move(0.0, 0.0, goal - z)
        arm.wait()
    g.open()
    g.wait()
    arm.move(0.0, 0.0, RETREAT)
    arm.wait()
