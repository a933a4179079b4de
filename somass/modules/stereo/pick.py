"""``pick``: pick up a block with two uncalibrated cameras (thesis §5.3.2, §7.4, appendix A).

    find-hand-stereo; calibrate
    hand-move-above-stereo(p); hand-move-down-half-stereo(p); hand-move-above-stereo(p)
    edge = choose one camera and get a block edge; hand-rotate-to-parallel(edge)
    z = vertical distance between hand and block
    open-fingers; hand-move-down(z); close-fingers; hand-move-up

The last descent is blind: "when the hand is close to the block there will
be an occlusion between the fingertips and the block" (§5.3.2), and "the
vertical distance between the hand and the block can be sufficiently
approximated by using the calibration matrix".  z is m3's component of
J⁻¹ x, x the image vector from the tool point to the block's centroid: the
tool point ends at the block's centre, between the fingers.  ``pick`` knows
neither the hand's height nor the block's (§5.6): less than chapter 4's
``hand-approach``.

``pick-using(p, jacobian)`` is the same with the J strategy given
(:mod:`~somass.modules.stereo.jacobian`: one J per pick, J updated on the
run, or Domingo's stored matrices); ``pick(p)``, the thesis's, updates J on
the run (§9.2), the strategy that copes with a camera knocked mid-pick.
"""
from __future__ import annotations



from somass.modules.stereo.calibrate import calibration_moves
from somass.modules.stereo.design import CAMERAS, FAMILY
from somass.modules.stereo.jacobian import Broyden, JacobianStrategy
from somass.modules.stereo.servo import SETTLE_FIRST, SETTLE_LAST
from somass.modules.stereo.devices import motor_arm
from somass.modules.stereo.views import BlockHandle, StereoServo
from somass.registry import ModuleFailure, behaviour, param

#: Degrees: beyond this an m3 motion's image leans from the image vertical in a camera, and "move above,
#: then down half" no longer decouples (§7.4: the vertical axis within about ±10°, plus the cameras' own
#: roll and perspective, a few degrees).
LEAN_LIMIT = 15.0


_ASSUMES = ("the hand is empty, above the working area and in view of both cameras",
            "the robot's vertical axis is within about ±10° of vertical (§7.4)",
            "the block has not moved since get-three-blocks saw it")
_FAILS = ("the vertical axis leans beyond what move-above-then-down-half tolerates",
          "the fingers closed on nothing", "(and its callees': J ill-conditioned, the servo not converging, "
                                           "a block not seen in both cameras)")
_COUPLING = ("closed-loop", "each servo move", "the hand is above the block, then the blind grasp")
_SECTION = "§5.3.2, §5.6, §5.7, §7.4, §9.2, appendix A"


@behaviour(
    "pick-using",
    objective="Pick up block p with the J strategy given: find the hand, J (calibrate, or the stored matrices), "
              "servo above, down half, above again, turn parallel on one camera, blind down by J's z, close, up.",
    params=(param("p", "handle", "in", "the block, a handle from get-three-blocks"),
            param("jacobian", "value", "in", "the J strategy (somass.modules.stereo.jacobian): Once, Broyden, Grid")),
    uses=("find-hand-stereo", "calibrate", "hand-move-above-stereo", "hand-move-down-half-stereo",
          "hand-rotate-to-parallel-fixed", "hand-move-motors", "open-fingers", "close-fingers"),
    level="ground",
    assumptions=_ASSUMES, failures=_FAILS, requires=("hand-empty",), ensures=("part-in-hand", "J-valid"),
    breaks=("hand-empty",), knows=(), senses=("stereo-cameras", "camera", "finger-sensor"), coupling=_COUPLING,
    section=_SECTION, family=FAMILY,
)
def pick_using(ctx, p, jacobian):
    if not isinstance(p, BlockHandle):
        raise ModuleFailure("pick", f"{p!r} is not a block handle (write it with get-three-blocks)")
    if not isinstance(jacobian, JacobianStrategy):
        raise ModuleFailure("pick", f"{jacobian!r} is not a J strategy (once, broyden or grid)")
    arm = motor_arm(ctx, "pick")
    hand = ctx.call("find-hand-stereo")
    if jacobian.calibrates:
        cal, hand = ctx.call("calibrate", hand)
        made = calibration_moves(cal)
    else:
        cal, made = jacobian.at(None, ctx.hand()), 0
    for cam in CAMERAS:
        if cal.lean(cam) > LEAN_LIMIT:
            raise ModuleFailure("pick", f"the hand's vertical axis leans {cal.lean(cam):.0f}° from the vertical in "
                                        f"the {cam} camera (at most {LEAN_LIMIT:g}° for move-above-then-down-half)")
    servo = StereoServo(hand, cal, jacobian, calibration_moves=made, settle=SETTLE_FIRST)
    ctx.call("hand-move-above-stereo", p, servo)       # a halving and another hand-move-above follow: loosely
    down = ctx.call("hand-move-down-half-stereo", p, servo)
    servo.settle, servo.verify = SETTLE_LAST, True      # the last: looked at again before the blind part
    ctx.call("hand-move-above-stereo", p, servo)
    # z from the last look above the block, while both cameras still see the fingertips side by side: the
    # rotation turns the hand about the tool point, so it does not change z, but may turn the tips edge-on
    # (looking again after the turn was tried: seen turned, the tips put the hand 1.8 mm off on average, against
    # 1.4 mm with the turns' landing errors left in; stereo-cell seeds 0-7)
    assert servo.error is not None        # hand-move-above-stereo looked at least once
    z = float((servo.cal.Jinv @ servo.error[:3])[2])
    ctx.call("hand-rotate-to-parallel-fixed", p, servo)
    if z >= 0.0:
        raise ModuleFailure("pick", "the block is not below the hand (J⁻¹ says up)")
    ctx.call("open-fingers")
    ctx.call("hand-move-motors", 0.0, 0.0, z)
    if not ctx.call("close-fingers"):
        ctx.call("open-fingers")
        ctx.call("hand-move-motors", 0.0, 0.0, -(z + down))
        raise ModuleFailure("pick", f"the fingers closed on nothing (block {p.index})")
    ctx.call("hand-move-motors", 0.0, 0.0, -(z + down))
    arm.wait()
    return servo


@behaviour(
    "pick",
    objective="Pick up block p: find the hand, calibrate, servo above, down half, above again, turn parallel "
              "on one camera, then blind down by the z J gives, close, and back up (J updated on the run).",
    params=(param("p", "handle", "in", "the block, a handle from get-three-blocks"),),
    uses=("pick-using",),
    assumptions=_ASSUMES, failures=_FAILS, requires=("hand-empty",), ensures=("part-in-hand", "J-valid"),
    breaks=("hand-empty",), knows=(), senses=("stereo-cameras", "camera", "finger-sensor"), coupling=_COUPLING,
    section=_SECTION, family=FAMILY,
)
def pick(ctx, p):
    return ctx.call("pick-using", p, Broyden())
