"""The ground motions of chapter 5 (thesis §7.4, appendix A): the RTX's motors and its fingers.

``hand-move-motors`` is the move every servo step makes (Δm = J⁻¹ e); the
fingers open and close; ``hand-move-to-place`` and ``put-on`` (``put_on``)
are the blind moves of stacking.
"""
from __future__ import annotations

from somass.modules.stereo.design import FAMILY
from somass.modules.stereo.devices import motor_arm
from somass.registry import ModuleFailure, behaviour, param

_SECTION = "§5.2, §7.4, appendix A"


@behaviour("hand-move-motors", objective="Move the hand's three positioning motors by (dm1, dm2, dm3), in their "
                                         "own units, and wait until it stops.",
           params=(param("dm1", "value"), param("dm2", "value"), param("dm3", "value")),
           failures=("the arm refuses the motion (a joint beyond its range)",), senses=("arm-position",),
           coupling="blind", section=_SECTION, family=FAMILY, level="ground")
def hand_move_motors(ctx, dm1, dm2, dm3):
    arm = motor_arm(ctx, "hand-move-motors")
    try:
        arm.move_motors(float(dm1), float(dm2), float(dm3))
    except ValueError as exc:       # the controller refuses a target beyond a joint's range
        raise ModuleFailure("hand-move-motors", f"the arm refuses the motion: {exc}") from None
    arm.wait()


@behaviour("open-fingers", objective="Open the fingers fully and wait until they stop.",
           coupling="blind", section=_SECTION, family=FAMILY, level="ground", breaks=("part-in-hand",),
           ensures=("hand-empty",))
def open_fingers(ctx):
    g = ctx.gripper()
    g.open()
    g.wait()


@behaviour("close-fingers", objective="Close the fingers and wait until they stop (on a block, or on nothing).",
           coupling="blind", senses=("finger-sensor",), section=_SECTION, family=FAMILY, level="ground",
           returns="whether the finger sensor says it holds something")
def close_fingers(ctx) -> bool:
    g = ctx.gripper()
    g.close()
    g.wait()
    return bool(g.holding)
