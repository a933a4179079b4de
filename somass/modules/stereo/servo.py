"""Servoing the hand on the image error through J⁻¹ (thesis §5.2, §5.3.1, §7.4).

``hand-move-above-stereo``: "repeat x = vector from hand to block p; v =
Jinv * x; hand-move(v.x) ;; no vertical motion; until no movement" (§7.4).
The vertical component dropped is m3's: the hand ends above the block along
the line an m3 motion makes, so a leaning vertical axis is compensated (J's
third column has the lean in it), as long as the decoupling of the
horizontal and vertical motions holds (§7.4: within about ±10°).

"Until no movement" is read as the listing has it: the move is made, and the
loop ends when the move it made was small.  Small is against the distance
still to go: a share (``servo.settle``: :data:`SETTLE_FIRST` for the
first hand-move-above-stereo of a pick, :data:`SETTLE_LAST` for the last) of the image error's length,
which is mostly the height still between hand and block.  Above the block at
the start that tolerance is loose (a halving and a second hand-move-above
follow); after the halving it is half as wide; and the last move made is
itself a correction, so what is left after it is J's error on a few pixels.
The last hand-move-above-stereo of a pick (``servo.verify``) does not trust
its last move: a move made from a good look with a J made 9-13 cm away can
take the hand millimetres off (J's columns are mended only along the moves
made), and what follows is blind.  So it looks once more, and goes on while
that look asks for a step of more than :data:`CHECK_PX`.
A fixed pixel threshold asks the first hand-move-above, 14 cm up, for an
alignment its J cannot give (the direction of J's m3 column is known to a
degree or two, which over 180 px of height is several pixels): on seeds 0-19
it spent five or six moves chasing a millimetre the halving then undid.

``hand-move-down-half-stereo``: v = J⁻¹ x, and m3 moves by half of v's m3
component.  What J is and whether a move changes it is the pick's
:mod:`~somass.modules.stereo.jacobian` strategy (``servo.jacobian``): one J
per pick, J corrected by every move seen (§9.2), or Domingo's stored
matrices interpolated at the hand (§5.7).
"""
from __future__ import annotations

import numpy as np

from somass.modules.stereo.design import FAMILY
from somass.modules.stereo.views import BlockHandle, StereoServo
from somass.registry import ModuleFailure, behaviour, param

STOP_PX = 0.6          #: pixels: a step whose predicted image motion is smaller is not made at all
#: the share of the image error's length a move may be and still count as "no movement" (after it is made),
#: for the hand-move-above-stereo a halving and another hand-move-above-stereo follow (``servo.settle``), and
#: for the last one, whose residual goes into the grasp.  Chosen on stereo-cell seeds 0-7 (1 mm of hand motion
#: is about 1.3 px): the last at 0.06 left grasps 1.43 mm off (mean) in 5.7 moves, at 0.03 1.19 mm in 6.8
SETTLE_FIRST = 0.06
SETTLE_LAST = 0.03
#: pixels: the last hand-move-above-stereo of a pick (``servo.verify``) looks again after its "no movement" and
#: stops only when the step that look asks for would move the image by less than this.  Tried once, at 1.0, on
#: stereo-cell seeds 120-134 (45 grasps): 1.26 -> 1.04 mm mean, max 6.31 -> 2.70 mm, 6.27 -> 6.84 moves a pick
CHECK_PX = 1.0
MAX_MOVES = 16         #: hand-move-above-stereo gives up after this many moves
MIN_GAIN = 0.25        #: the least share of J⁻¹'s step a move takes once steps stop closing in
#: A servo step is cut to this share of the image error's length when J⁻¹ asks for more than the
#: step limit in one go (a move far from where J was made is not linear)
MAX_STEP_PX = 250.0


def current(ctx, servo: StereoServo) -> None:
    """servo.cal as the pick's strategy has it with the hand where it is now."""
    servo.cal = servo.jacobian.at(servo.cal, ctx.hand())


def error(ctx, block: BlockHandle, servo: StereoServo, expect=None) -> np.ndarray:
    """The image error (x_L, x_R, y_L, y_R), block minus hand, with the hand found again.

    *expect* is the image change the last move should have made (J's prediction), to find the tips by.
    """
    servo.hand = ctx.call("locate-hand-stereo", servo.hand, expect)
    return ctx.call("find-block-stereo", block) - servo.hand.image


@behaviour(
    "hand-move-above-stereo",
    objective="Move the hand above the block, no vertical motion: v = J⁻¹ x of the image vector from hand "
              "to block, move by v's horizontal part, until no movement.",
    params=(param("p", "value", doc="BlockHandle: the block"), param("servo", "value", doc="StereoServo (J, hand)")),
    assumptions=("J is valid near the hand (made nearby, the cameras unmoved)",
                 "the hand's vertical axis is within about ±10° of vertical (§7.4)",
                 "hand and block stay apart in both images"),
    uses=("locate-hand-stereo", "find-block-stereo", "hand-move-motors"),
    failures=("the servo does not converge",),
    requires=("J-valid", "camera-sees-hand", "hand-empty"),
    knows=("threshold: no movement is a step under a pixel",), senses=("stereo-cameras",),
    coupling=("closed-loop", "each move (look and move)", "the next move would shift the image under a pixel"),
    section="§5.3, §7.4, appendix A", family=FAMILY, level="ground",
    returns="the moves made",
)
def hand_move_above_stereo(ctx, p: BlockHandle, servo: StereoServo) -> int:
    expect = None
    gain, last = 1.0, None
    made, before = None, None
    shift = 0.0
    checking = False
    for moves in range(MAX_MOVES):
        x = error(ctx, p, servo, expect)
        if made is not None:
            # what the move did, seen against the block (which has not moved): a knocked camera shifts both alike
            servo.cal = servo.jacobian.seen(servo.cal, made, before - x)
        current(ctx, servo)
        servo.error = x
        v = servo.cal.Jinv @ x[:3]
        v[2] = 0.0
        seen = servo.cal.full @ v
        shift = float(np.linalg.norm(seen[:3]))
        if shift < STOP_PX or (checking and shift < CHECK_PX):
            return moves
        if last is not None and shift > 0.7 * last:
            gain = max(MIN_GAIN, 0.5 * gain)    # not closing in: backlash or a J made elsewhere; take smaller steps
        last = shift
        v *= gain
        if shift * gain > MAX_STEP_PX:
            v *= MAX_STEP_PX / (shift * gain)
        before, made = x, v.copy()
        ctx.call("hand-move-motors", float(v[0]), float(v[1]), 0.0)
        expect = servo.cal.full @ v
        servo.moves += 1
        if shift * gain < servo.settle * float(np.linalg.norm(x[:3])):
            # no movement: the move just made was within the tolerance of the distance still to go (the next
            # module finds the hand again; J says the move left the height, m3 of J⁻¹ x, as it was)
            servo.error = x - expect
            if servo.verify:
                # the last one: look again before the blind part, and go on while that look asks for more than
                # CHECK_PX (a move J mispredicted far from where J was made is caught here, not in the grasp)
                checking = True
                continue
            return moves + 1
    raise ModuleFailure("hand-move-above-stereo", f"the servo did not converge in {MAX_MOVES} moves "
                                                  f"(still {shift:.1f} px to go; J: condition {servo.cal.condition:.1f})")


@behaviour(
    "hand-move-down-half-stereo",
    objective="Move the hand down half the height between hand and block: v = J⁻¹ x, m3 by v.z / 2.",
    params=(param("p", "value", doc="BlockHandle: the block"), param("servo", "value", doc="StereoServo (J, hand)")),
    assumptions=("the hand is above the block (hand-move-above-stereo)", "J is valid"),
    uses=("locate-hand-stereo", "find-block-stereo", "hand-move-motors"),
    failures=("the block is not below the hand",),
    requires=("J-valid", "camera-sees-hand"),
    senses=("stereo-cameras",), coupling="sense-once",
    section="§5.3.1, §7.4, appendix A", family=FAMILY, level="ground",
    returns="the m3 motion made",
)
def hand_move_down_half_stereo(ctx, p: BlockHandle, servo: StereoServo) -> float:
    current(ctx, servo)
    before = error(ctx, p, servo)
    v = servo.cal.Jinv @ before[:3]
    if v[2] >= 0.0:
        raise ModuleFailure("hand-move-down-half-stereo", "the block is not below the hand (J⁻¹ says up)")
    dz = 0.5 * float(v[2])
    move = np.array([0.0, 0.0, dz])
    ctx.call("hand-move-motors", *move)
    after = error(ctx, p, servo, servo.cal.full @ move)
    # with J updated on the run, what the descent looked like (against the block) is J's vertical column here
    servo.cal = servo.jacobian.seen(servo.cal, move, before - after)
    servo.error = after
    servo.moves += 1
    return dz
