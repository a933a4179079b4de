"""``calibrate-with-block``: J from three small moves, the held block as the reference (thesis §7.5, §6.3, §5.2).

"Same as calibrate but use block in hand instead of the hand" (appendix A):
"it is simpler to find the block than the hand" (§7.5), and the fingers
cannot be opened and closed to find the tips without dropping the block.
Each view of the head needs its own J (§6.3: "the hand performs
self-calibration for this view"), so the mating modules call it after every
change of view.  The moves and the checks are chapter 5's
(:mod:`somass.modules.stereo.calibrate`): each move shifts the image at least
``three_moves.MIN_SHIFT`` pixels, and the three image motions must be independent.
"""
from __future__ import annotations

from somass.modules.active.design import FAMILY
from somass.modules.active.state import BlockServo
from somass.modules.stereo.calibrate import estimate
from somass.modules.stereo.devices import motor_arm
from somass.modules.stereo.three_moves import measure
from somass.registry import behaviour, param

#: The calibration moves (m1, m2 in degrees, m3 in mm), larger than chapter 5's (2°, 2°, 12 mm): J's vertical
#: column is carried over the whole height between the blocks (some 10 cm), and the RTX's half millimetre of
#: repeatability on a 12 mm move tilts it by some 3°, which is 5 mm at the bottom; 30 mm makes it 1°.
STEPS = (3.0, 3.0, 30.0)


@behaviour(
    "calibrate-with-block",
    objective="Find the map J between hand motion and image motion with the block in the hand as the "
              "reference: move each motor a little and observe the held block's centroid in both cameras.",
    params=(param("servo", "value", doc="BlockServo, or None to find the two blocks first"),),
    assumptions=("the hand holds a block above the one on the table", "the head does not move meanwhile",
                 "the map is linear over the working area of one mating (§5.2)"),
    uses=("track-blocks", "hand-move-motors", "hand-rotate"),
    failures=("a motor's move does not show in the images", "J is ill-conditioned"),
    requires=("part-in-hand",), ensures=("J-valid",),
    knows=("size: the calibration moves (chapter 5's)", "threshold: the least image shift of a move"),
    senses=("stereo-cameras",), coupling="sense-once",
    section="§5.2, §6.3, §7.5, appendix A", family=FAMILY, level="ground",
    returns="the BlockServo with its J",
)
def calibrate_with_block(ctx, servo: BlockServo | None) -> BlockServo:
    motor_arm(ctx, "calibrate-with-block")
    servo = ctx.call("track-blocks", servo, None)
    cal = servo.cal
    tracked = [servo]

    def move(dm):
        ctx.call("hand-move-motors", *dm)
        if dm[2] == 0.0:
            ctx.call("hand-rotate", -float(dm[0] + dm[1]))     # keep the block's yaw (the wrist turns with the arm)

    def look(dm):
        guess = cal.full @ dm if cal is not None else None
        tracked.append(ctx.call("track-blocks", tracked[-1], guess))
        return tracked[-1].image()

    m = measure("calibrate-with-block", servo.image(), STEPS, move, look)
    servo = tracked[-1]
    servo.cal = estimate(m.moves, m.vectors, "calibrate-with-block")
    servo.log.append(f"calibrate-with-block: condition {servo.cal.condition:.1f}")
    return servo
