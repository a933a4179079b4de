"""``calibrate-with-triangle``: J from three small moves, the hand's triangle's tip as the hand (thesis §5.2, §5.3.1).

"The matrix of equation (5.6) was constructed as described above" (§5.3.1):
``calibrate``'s three motor moves and its solution J = ΔP ΔM⁻¹ with the
condition check (:func:`somass.modules.stereo.calibrate.estimate`, the same
moves and thresholds), the hand's reference being the tip of its triangle
instead of the fingertips' midpoint, as appendix A's
``calibrate-with-block`` is "same as calibrate but use block in hand instead
of the hand" (§7.1: a longer name marks a variant).
"""
from __future__ import annotations

from somass.modules.stereo.calibrate import LOOP_SPEC, STEPS, estimate
from somass.modules.stereo.devices import motor_arm
from somass.modules.stereo.three_moves import measure
from somass.modules.stereo.triangle_views import TrianglePair
from somass.registry import behaviour, param


@behaviour(
    "calibrate-with-triangle",
    objective="Find the approximate map J between hand motion and image motion with the hand's triangle's tip "
              "as the hand: move each motor a little, observe the three image vectors, solve for J (eq. 5.6).",
    params=(param("tips", "value", doc="TrianglePair: the tips before the moves"),),
    assumptions=("the map is linear over the working area (§5.2)", "the cameras do not move",
                 "both triangles stay in view of both cameras for small motor moves"),
    uses=("hand-move-motors", "find-triangles-stereo"),
    requires=("camera-sees-hand",), **LOOP_SPEC,
    section="§5.2, §5.3.1, appendix A (calibrate-with-block)",
    returns="(Calibration, TrianglePair after the moves, the moves made)",
)
def calibrate_with_triangle(ctx, tips: TrianglePair):
    motor_arm(ctx, "calibrate-with-triangle")
    seen = [tips]

    def look(dm):
        seen.append(ctx.call("find-triangles-stereo"))
        return seen[-1].image

    m = measure("calibrate-with-triangle", tips.image, STEPS, lambda dm: ctx.call("hand-move-motors", *dm), look)
    return estimate(m.moves, m.vectors, "calibrate-with-triangle"), seen[-1], m.made
