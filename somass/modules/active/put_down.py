"""``hand-put-block-down``: from the side view, put the held block down on the other (thesis §6.3, §6.7, appendix A).

    calibrate-with-block; hand-move-above-approximate
    z = calculate gap; hand-move-down(z/2); hand-move-above-precise
    window at gap use right camera; mate-blocks
    open-fingers; hand-move-up                                   (appendix A)

"The hand self-calibrates again for this view and moves to align the two
blocks vertically, then moves half way down, aligns them again to improve
the accuracy (hand-move-above-precise), then slowly puts down the block
until the two blocks mate using visual feedback (mate-blocks)" (§6.3).  The
gap is measured in the left camera, between the held block's bottom and the
table block's top, and turned into m3 units by J's vertical column (pixels
of y_L per unit of m3): the distance is never known in millimetres.  The
halving and the precise alignment are repeated until the gap is under
:data:`HALVE_UNTIL` (the thesis does them once; see there why).
"""
from __future__ import annotations

import numpy as np

from somass.modules.active.design import FAMILY, LEFT
from somass.modules.active.attract import MIN_UPDATE_PX
from somass.modules.active.mate import GAP_PX, SLOW
from somass.modules.active.seeing import band
from somass.modules.stereo.calibrate import updated
from somass.registry import ModuleFailure, behaviour

RETREAT = 60.0      #: m3 units (mm on the RTX's zed) the hand rises after letting go
#: pixels: the hand goes down half the gap and aligns again until the gap is under this (some 25 mm in
#: the side view; below some 15 px the two blocks' side edges come too near to tell apart: seed 1014's last
#: alignment at 9 mm turned 1.4 mm into 8.6).  The thesis halves once; J's vertical column, good to a degree or two, carried over the
#: first half (7-8 cm) left the held block 3-4 mm off (seed 4), so the halving is repeated, as chapter 5's
#: triangles are (§5.3.1), each descent also correcting that column.
HALVE_UNTIL = 40.0
#: m3 units (mm on the RTX's zed) the hand presses on at the slow speed after mate-blocks stops it; the
#: force-limited z stops it on the block below.  Our addition to the thesis's sequence (the gap before
#: the press is reported beside the gap at release: somass experiment stack-two-blocks).
PRESS = 5.0
MAX_HALVINGS = 4


@behaviour(
    "hand-put-block-down",
    objective="Put the held block down on the other from the side view: calibrate on it, servo above, down "
              "half the gap and align by the vertical edges until the gap is small, mate under visual feedback, "
              "press 5 mm, let go, move up.",
    assumptions=("the head looks along the mating surfaces (view-gap)",
                 "the held block is above the other, parallel to it (align-blocks)"),
    uses=("calibrate-with-block", "hand-move-above-approximate", "track-blocks", "hand-move-motors",
          "hand-move-above-precise", "mate-blocks", "open-fingers"),
    failures=("the held block is not above the other in the image",
              "(its callees': J ill-conditioned, the servo not converging, the gap not closing)"),
    requires=("part-in-hand",), ensures=("hand-empty",), breaks=("part-in-hand",),
    knows=("height: the rise after letting go, 60 mm", "height: the press after mating, 5 mm",
           "threshold: halve the gap until it is under 40 px"), senses=("stereo-cameras", "camera", "z-force"),
    coupling=("closed-loop", "each servo move, then each window grab", "the gap is closed"),
    section="§6.3, §6.7, appendix A", family=FAMILY,
)
def hand_put_block_down(ctx):
    servo = ctx.call("calibrate-with-block", None)
    ctx.call("hand-move-above-approximate", servo, True)
    h, t = servo.held[LEFT].shape, servo.table[LEFT].shape
    gap_px = band(ctx.camera(LEFT).grab(colour=True), h, t)
    if gap_px is None:
        gap_px = t.top - h.bottom
    per_unit = float(servo.cal.full[2, 2])       # image y_L per unit of m3 (negative: up is image-up)
    if gap_px <= 0.0 or per_unit >= 0.0:
        raise ModuleFailure("hand-put-block-down", f"the held block is not above the other in the left camera "
                                                   f"(gap {gap_px:.0f} px)")
    for _ in range(MAX_HALVINGS):
        move = np.array([0.0, 0.0, -0.5 * gap_px / -per_unit])
        before = servo.image()
        ctx.call("hand-move-motors", *move)
        servo = ctx.call("track-blocks", servo, servo.cal.full @ move)
        # what the descent looked like is J's vertical column here, nearer the block below (§9.2)
        if float(np.linalg.norm((servo.image() - before)[:3])) > MIN_UPDATE_PX:
            servo.cal = updated(servo.cal, move, servo.image() - before)
        servo.moves += 1
        ctx.call("hand-move-above-precise", servo)
        servo = ctx.call("track-blocks", servo, None)
        h, t = servo.held[LEFT].shape, servo.table[LEFT].shape
        seen = band(ctx.camera(LEFT).grab(colour=True), h, t)
        gap_px = seen if seen is not None else t.top - h.bottom
        per_unit = float(servo.cal.full[2, 2])
        if gap_px <= HALVE_UNTIL or per_unit >= 0.0:
            break
    servo = ctx.call("track-blocks", servo, None)
    ctx.call("mate-blocks", servo, GAP_PX)
    # then a short press at the slow speed, stopped by the block below (the force-limited z), as chapter 5's
    # put-on aims below its support: a gap hidden by a view a degree or two off level is closed
    arm = ctx.hand()
    speed, arm.speed = arm.speed, SLOW
    try:
        ctx.call("hand-move-motors", 0.0, 0.0, -PRESS)
    finally:
        arm.speed = speed
    ctx.call("open-fingers")
    ctx.call("hand-move-motors", 0.0, 0.0, RETREAT)
    return servo
