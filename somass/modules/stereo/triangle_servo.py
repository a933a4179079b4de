"""The triangles' two error-reducing processes: above, then down half (thesis §5.3.1, §5.2).

"The motion strategy adopted in this case was to move the hand so as to
align the two triangles vertically and then move downward half the
calculated goal distance.  The motion was decoupled into two separate error
reducing processes" (§5.3.1).  Both work on the image error from the hand's
tip to the table's, x = (x_L, x_R, y_L) of the table's tip minus the hand's,
through J⁻¹ (equation 5.5):

* ``hand-move-above-triangle``: v = J⁻¹ x, its m3 component dropped, the hand
  moved by the rest, until a step would move the image by less than
  :data:`STOP_PX` (chapter 5's ``hand-move-above-stereo``, with the tips for
  the fingertips and the block);
* ``hand-move-down-half-triangle``: m3 by half of v's m3 component (chapter 5's
  ``hand-move-down-half-stereo``).

Each move that shifted the hand's tip by more than :data:`MIN_UPDATE_PX`
corrects J along the move it made (Broyden's rank-one update,
:func:`somass.modules.stereo.calibrate.updated`; §9.2): J is made 20 cm above
the table, and perspective changes it on the way down.
"""
from __future__ import annotations

import numpy as np

from somass.modules.stereo.calibrate import updated
from somass.modules.stereo.design import FAMILY
from somass.modules.stereo.triangle_views import TriangleServo
from somass.registry import ModuleFailure, behaviour, param

STOP_PX = 0.6          #: pixels: a horizontal step whose predicted image motion is smaller is "no movement"
MAX_MOVES = 12         #: hand-move-above-triangle gives up after this many moves
#: pixels: a move that shifted the tip's image less than this does not correct J (a tenth of a pixel of
#: noise in a 1 px move would be a tenth of the map)
MIN_UPDATE_PX = 10.0
MIN_GAIN = 0.25        #: the least share of J⁻¹'s step a move takes once steps stop closing in
MAX_STEP_PX = 250.0    #: a step is cut to move the image at most this far (far from where J was made)
#: mm (m3): J⁻¹ saying the hand's tip is this far below the table's is not noise: the tips have passed
BELOW_MM = 1.0
#: mm (m3): a remaining height under this is no height: the halving is not made
MIN_DESCENT = 0.05


def look(ctx, servo: TriangleServo, moved=None) -> None:
    """Find both tips again; *moved*: the motor move just made, which corrects J if the image showed it."""
    before = servo.tips.image
    servo.tips = ctx.call("find-triangles-stereo")
    if moved is not None:
        seen = servo.tips.image - before
        if float(np.linalg.norm(seen[:3])) > MIN_UPDATE_PX:
            servo.cal = updated(servo.cal, moved, seen)          # what the move really did (§9.2)


@behaviour(
    "hand-move-above-triangle",
    objective="Move the hand's triangle above the table's, no vertical motion: v = J⁻¹ x of the image vector "
              "from tip to tip, move by v's horizontal part, until no movement.",
    params=(param("servo", "value", doc="TriangleServo (J, the tips)"),),
    assumptions=("J is valid near the hand (made nearby, the cameras unmoved)",
                 "the hand's vertical axis is within about ±10° of vertical (§7.4)",
                 "the tips stay in both views"),
    uses=("find-triangles-stereo", "hand-move-motors"),
    failures=("the servo does not converge",),
    requires=("J-valid", "camera-sees-hand"),
    knows=("threshold: no movement is a step under a pixel",), senses=("stereo-cameras",),
    coupling=("closed-loop", "each move (look and move)", "the next move would shift the image under a pixel"),
    section="§5.3.1, §5.2", family=FAMILY, level="ground",
    returns="the moves made",
)
def hand_move_above_triangle(ctx, servo: TriangleServo) -> int:
    gain, last, made = 1.0, None, None
    shift = float("nan")
    for moves in range(MAX_MOVES + 1):
        look(ctx, servo, made)
        v = servo.cal.Jinv @ servo.tips.error[:3]
        v[2] = 0.0
        shift = float(np.linalg.norm((servo.cal.full @ v)[:3]))
        if shift < STOP_PX:
            return moves
        if moves == MAX_MOVES:
            break
        if last is not None and shift > 0.7 * last:
            gain = max(MIN_GAIN, 0.5 * gain)    # not closing in: backlash, or J made elsewhere; smaller steps
        last = shift
        v *= gain
        if shift * gain > MAX_STEP_PX:
            v *= MAX_STEP_PX / (shift * gain)
        made = v.copy()
        ctx.call("hand-move-motors", float(v[0]), float(v[1]), 0.0)
        servo.moves += 1
    raise ModuleFailure("hand-move-above-triangle", f"the servo did not converge in {MAX_MOVES} moves "
                                                    f"(still {shift:.1f} px to go; J: condition {servo.cal.condition:.1f})")


@behaviour(
    "hand-move-down-half-triangle",
    objective="Move the hand down half the height between the tips: v = J⁻¹ x, m3 by v.z / 2.",
    params=(param("servo", "value", doc="TriangleServo (J, the tips as last seen)"),),
    assumptions=("the hand's triangle is above the table's (hand-move-above-triangle)", "J is valid"),
    uses=("find-triangles-stereo", "hand-move-motors"),
    failures=("the hand's tip is below the table's",),
    requires=("J-valid", "camera-sees-hand"),
    knows=("threshold: the least height worth halving",), senses=("stereo-cameras",), coupling="sense-once",
    section="§5.3.1, §5.2", family=FAMILY, level="ground",
    returns="the m3 motion made (0 when the tips are level)",
)
def hand_move_down_half_triangle(ctx, servo: TriangleServo) -> float:
    v = servo.cal.Jinv @ servo.tips.error[:3]
    if v[2] > BELOW_MM:
        raise ModuleFailure("hand-move-down-half-triangle", f"the hand's tip is below the table's "
                                                            f"(J⁻¹ says up by {v[2]:.1f} mm of m3)")
    if v[2] > -MIN_DESCENT:
        return 0.0
    dz = 0.5 * float(v[2])
    move = np.array([0.0, 0.0, dz])
    ctx.call("hand-move-motors", *move)
    servo.moves += 1
    look(ctx, servo, move)
    return dz
