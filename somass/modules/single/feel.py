"""Feeling for the part's top with the closed fingers (thesis §4.4.1's hand-move-down-close; figure 4-15).

Beyond the thesis: a cube lying behind the handle can look like the top edge
in the picture, and no silhouette tells the two apart; the hand can, because
its z axis stops on whatever the closed fingers meet (force limited, docs/architecture.md §5).
"""
from __future__ import annotations

import numpy as np

from somass.modules.single.design import FAMILY, PROBE_CLEAR, PROBE_STEP
from somass.modules.single.pictures import rig
from somass.registry import ModuleFailure, behaviour, param

PROBE_DEPTH = 12.0      #: mm below the top the fingers may go looking for it
TOUCH_TOL = 5.0         #: mm: a touch this close to the top's height is the top
MAX_STEP_IN = 72.0      #: mm: the furthest hand-move-down-close steps towards the camera
FEEL_REACH = 2.0        #: cubes: the furthest feel-across steps each way before it stops looking for the face's side


def touch(ctx, top: float) -> float:
    """Lower the closed fingers from just above *top* until they meet something; the tool point's height then."""
    hand = ctx.hand()
    ctx.call("hand-move", 0.0, 0.0, -(hand.here().position[2] - (top + ctx.hand_shape.tip_length / 2.0 - PROBE_DEPTH)))
    hand.wait()
    return float(hand.here().position[2])


@behaviour(
    "hand-move-down-close",
    objective="Feel for the part's top with the closed fingers (the z axis is force limited): confirm that the "
              "hand is over the grasped cube's top face, or step towards the camera until it is.",
    params=(param("top", "value", doc="the height of the part's top face (mm), from the plan's location"),
            param("inward", "value", doc="unit approach-plane direction towards the camera (base frame)")),
    assumptions=("the hand is empty, a few mm above the top edge the camera chose",
                 "the topmost cube is the grasped one (SOMASS presents parts so, §4.6)"),
    uses=("hand-move",),
    failures=("touched something well above the part's top", "no top face within reach towards the camera"),
    section="§4.4.1 (hand-move-down-close), beyond the thesis: figure 4-15's hidden edge", family=FAMILY,
    level="ground",
    returns="mm the hand had to step towards the camera to find the top face (0 when the camera's edge was right)",
)
def hand_move_down_close(ctx, top: float, inward: np.ndarray) -> float:
    """Why: a cube lying *behind* the handle can rise above its far edge in the picture (a steep view of
    the ell); its edge then looks like the top edge, and no silhouette can tell the two apart.  The hand
    can: its z axis stops on whatever the closed fingers meet (docs/architecture.md §5)."""
    hand, gripper, _, _ = rig(ctx)
    tip_length = ctx.hand_shape.tip_length
    hand.wait()
    gripper.close()
    gripper.wait()
    start = hand.here()
    above = top + tip_length / 2.0 + PROBE_CLEAR
    ctx.call("hand-move", 0.0, 0.0, above - start.position[2])
    hand.wait()
    stepped = 0.0
    try:
        while True:
            z = touch(ctx, top)
            if z > top + tip_length / 2.0 + TOUCH_TOL:
                raise ModuleFailure("hand-move-down-close", f"touched something {z - top - tip_length / 2.0:.0f} mm "
                                                            "above the part's top")
            if z > top + tip_length / 2.0 - TOUCH_TOL:
                return stepped
            if stepped >= MAX_STEP_IN:
                raise ModuleFailure("hand-move-down-close", f"no top face within {MAX_STEP_IN:.0f} mm towards the camera")
            ctx.call("hand-move", 0.0, 0.0, above - z)
            hand.wait()
            ctx.call("hand-move", float(inward[0]) * PROBE_STEP, float(inward[1]) * PROBE_STEP, 0.0)
            hand.wait()
            stepped += PROBE_STEP
    finally:
        ctx.call("hand-move", 0.0, 0.0, above - hand.here().position[2])
        hand.wait()
        gripper.open()
        gripper.wait()


def feel_across(ctx, top: float, across: np.ndarray) -> float | None:
    """With the closed fingers over the top face, step each way along *across* until they come off it.

    Returns how far the face's middle is from the start along *across* (mm), or None if the fingers
    were not on the face to begin with.  The closed fingertips' footprint is the finger thickness either side.
    """
    hand, gripper, _, _ = rig(ctx)
    tip_length, finger_thickness = ctx.hand_shape.tip_length, ctx.hand_shape.finger_thickness
    gripper.close()
    gripper.wait()
    above = top + tip_length / 2.0 + PROBE_CLEAR
    start = np.asarray(hand.here().position[:2])
    ends = []
    try:
        for sign in (1.0, -1.0):
            n = 0
            while n * PROBE_STEP <= FEEL_REACH * ctx.cube:
                z = touch(ctx, top)
                ctx.call("hand-move", 0.0, 0.0, above - hand.here().position[2])
                hand.wait()
                if z < top + tip_length / 2.0 - TOUCH_TOL:
                    break
                ctx.call("hand-move", *(sign * PROBE_STEP * across), 0.0)
                hand.wait()
                n += 1
            if n == 0:
                return None
            ends.append(sign * ((n - 0.5) * PROBE_STEP + finger_thickness))
            back = start - np.asarray(hand.here().position[:2])
            ctx.call("hand-move", float(back[0]), float(back[1]), 0.0)
            hand.wait()
    finally:
        gripper.open()
        gripper.wait()
    return 0.5 * (ends[0] + ends[1])
