"""``align-triangles``: Conkie's experiment, the hand's triangle's tip onto the table's (thesis §5.3.1, figure 5-2).

"The tips of two triangles were detected in both cameras.  The goal was to
align them in 3D space.  The matrix of equation (5.6) was constructed ...
then the motion strategy adopted in this case was to move the hand so as to
align the two triangles vertically and then move downward half the
calculated goal distance ... The goal position was achieved by repeating
these processes several times" (§5.3.1): find the tips, calibrate, then
(above; down half) until the image error stops shrinking — the length of x
after a move above is not below :data:`SHRINK` of the least before it, :data:`PATIENCE` times in a row, or is under :data:`FLOOR_PX`, the tips' noise.  The
thesis: "within 1.2 mm in every one of a dozen runs, with approximately
eight iterations" from a hand 20 cm high (200 mm / 2⁸ ≈ 0.8 mm).

The thesis gives no listing for it (it was Conkie's, before the catalogue of
appendix A), so the name follows §7.1; there is no plan of it either: the
loop "repeat until the error stops shrinking" is not a plan's.
"""
from __future__ import annotations

from somass.modules.stereo.design import FAMILY
from somass.modules.stereo.devices import motor_arm
from somass.modules.stereo.triangle_views import TriangleServo
from somass.registry import ModuleFailure, behaviour

#: an iteration's error not below this share of the least error before it has "stopped shrinking" (a halving
#: shrinks it by half while the height dominates it; a pixel's noise and the RTX's repeatability do not)
SHRINK = 0.8
#: iterations in a row that must fail to shrink the error before it has stopped shrinking: one halving can
#: fall short by the RTX's repeatability (0.25 mm sd a landing) when a millimetre or two is left
PATIENCE = 2
#: pixels: an error under this is the tips' own noise (their fitted edges scatter by about a tenth of a pixel):
#: it cannot be told to shrink any more
FLOOR_PX = 0.25
MAX_ITERATIONS = 16    #: 200 mm halved 16 times is 3 µm: more is not converging
#: pixels: an error that stopped shrinking above this is no convergence (about 2 mm at 70 cm; the thesis's
#: 1.2 mm is about a pixel and a half, the noise floor a few tenths of one)
CONVERGED_PX = 3.0


@behaviour(
    "align-triangles",
    objective="Bring the tip of the triangle on the hand onto the tip of the triangle on the table: find both "
              "tips in both cameras, calibrate, then move above and down half until the error stops shrinking.",
    assumptions=("both triangles are in view of both cameras, the hand's above the table's",
                 "the map from motor space to image space is near linear over the hand's path (§5.2)",
                 "the hand's vertical axis is within about ±10° of vertical (§7.4)", "the cameras do not move"),
    uses=("find-triangles-stereo", "calibrate-with-triangle", "hand-move-above-triangle",
          "hand-move-down-half-triangle"),
    failures=("a triangle's tip is not seen in a camera", "J is ill-conditioned",
              "the error stopped shrinking far from the goal", "no convergence in the iterations allowed"),
    requires=("camera-sees-hand",), ensures=("J-valid",),
    knows=("threshold: the error stops shrinking: twice not below 0.8 of the least before, or under 0.25 px",
           "threshold: converged within 3 px"),
    senses=("stereo-cameras",),
    coupling=("closed-loop", "each iteration (above, then down half)", "the image error stops shrinking"),
    section="§5.3.1", family=FAMILY, level="task",
    returns="TriangleServo: the moves, iterations and errors it took",
)
def align_triangles(ctx) -> TriangleServo:
    motor_arm(ctx, "align-triangles")
    tips = ctx.call("find-triangles-stereo")
    cal, tips, made = ctx.call("calibrate-with-triangle", tips)
    servo = TriangleServo(tips, cal, calibration_moves=made)
    least, stale = float("inf"), 0
    for _ in range(MAX_ITERATIONS):
        ctx.call("hand-move-above-triangle", servo)
        e = float((servo.tips.error[:3] ** 2).sum() ** 0.5)
        servo.errors.append(e)
        stale = stale + 1 if e > SHRINK * least else 0
        least = min(least, e)
        if e < FLOOR_PX:
            return servo
        if stale >= PATIENCE:
            if least > CONVERGED_PX:
                raise ModuleFailure("align-triangles", f"the image error stopped shrinking at {least:.1f} px "
                                                       f"after {servo.iterations} iterations")
            return servo
        ctx.call("hand-move-down-half-triangle", servo)
        servo.iterations += 1
    raise ModuleFailure("align-triangles", f"no convergence in {MAX_ITERATIONS} iterations "
                                           f"(still {servo.errors[-1]:.1f} px)")
