"""``align-blocks``: above the table block and parallel to it, seen from above (thesis §6.3, §7.5, appendix A).

    find-hand-stereo; calibrate-with-block
    hand-move-above-approximate; hand-with-block-rotate-to-parallel     (appendix A)

``find-hand-stereo`` is left out: it finds the fingertips by closing and
opening the fingers (§4.6), which would drop the block, and
``calibrate-with-block`` does not need the tips: it follows the block.

A servo that does not converge was working with a J made where the block was
(some 10 cm away, 3° of calibration moves: §5.2's linearity holds only
nearby); it is calibrated again where the block is now and servoes once more
(diagnosis seed 107: 9.3 px to go after 12 moves), before the module fails.
"""
from __future__ import annotations

from somass.modules.active.design import FAMILY
from somass.registry import ModuleFailure, behaviour


@behaviour(
    "align-blocks",
    objective="Put the held block above the table block and turn it parallel to it: calibrate on the held "
              "block, servo by the shape attractor, rotate to parallel.",
    assumptions=("the hand holds a block above the other, both seen apart from above (view-closeup, "
                 "head-vertical)",),
    uses=("calibrate-with-block", "hand-move-above-approximate", "hand-with-block-rotate-to-parallel"),
    failures=("(its callees': J ill-conditioned, the servo not converging after a second calibration, "
              "no bottom edge seen)",),
    requires=("part-in-hand",), ensures=("part-in-hand", "J-valid"),
    senses=("stereo-cameras",),
    coupling=("closed-loop", "each servo move and each turn", "above the table block and parallel to it"),
    section="§6.3, §7.5, appendix A", family=FAMILY,
)
def align_blocks(ctx):
    servo = ctx.call("calibrate-with-block", None)
    try:
        ctx.call("hand-move-above-approximate", servo, True)
    except ModuleFailure as exc:
        if exc.module != "hand-move-above-approximate" or "did not converge" not in exc.reason:
            raise
        servo = ctx.call("calibrate-with-block", servo)      # J made here, nearer the goal
        ctx.call("hand-move-above-approximate", servo, True)
    ctx.call("hand-with-block-rotate-to-parallel", servo)
    return servo
