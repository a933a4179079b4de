"""reach: find the part with the camera and bring the hand to it (thesis §4.4-4.8, §7.3, appendix A).

``reach`` replaces ``zpatget`` in a SOMASS plan (§4.8) and updates the plan's
location by reference, so that ``zget`` picks the part where it really is
(§7.3).  Its strategy is four modules in turn: ``meeting``,
``head-follow-hand-to``, ``find-part``, ``hand-approach``.
"""
from __future__ import annotations

from dataclasses import replace

from somass.geometry import Transform
from somass.modules.single import servo as sv
from somass.modules.single.design import FAMILY, SPEED
from somass.modules.single.views import ReachResult
from somass.registry import behaviour, param


def reach_run(ctx, p: Transform) -> ReachResult:
    """``reach``'s strategy (§7.3), returning what it found; :func:`reach` writes it back into the plan."""
    hand = ctx.hand()
    speed = hand.speed
    try:
        ctx.call("meeting")
        hand.speed = SPEED
        ctx.call("head-follow-hand-to", p)
        view = ctx.call("find-part")
        result = ctx.call("hand-approach", view)
    finally:
        hand.speed = speed
    return replace(result, yaw=sv.nearest_yaw(result.yaw, p.yaw))


@behaviour(
    "reach",
    objective="Move the hand to the nominal position of part p, locate the part with the camera, "
              "then move the hand to it; update p to where the part really is.",
    params=(param("p", "transform", "inout", "the part's nominal location; updated to its observed location"),),
    assumptions=("the part lies within ±30 mm and ±40° of p (§4.8; the thesis's limit was ±15°)",
                 "the camera can see the hand at the meeting place",
                 "the part stands out from the dark table",
                 "the camera looks at the fingers roughly head-on, from the hand's −x side (§4.4)"),
    uses=("meeting", "head-follow-hand-to", "find-part", "hand-approach"),
    failures=("meeting: the camera cannot see the hand marker",
              "find-part: no good edge below the hand in 3 tries",
              "find-part: low contrast",
              "find-fingertips: the fingertips are too small in the image",
              "hand-approach: the camera is near the horizontal",
              "head-find-view: the view is still steeper than 50° after 6 moves",
              "hand-feel-parallel: the top face's far edge is not within 24 mm of where the camera saw it",
              "hand-feel-parallel: the hand is still turned from the edge it feels after 6 turns"),
    requires=("hand-empty", "part-near-nominal(p)"),
    ensures=("part-at-nominal(p)", "hand-near(p)", "camera-aimed-at(p)", "camera-sees-hand", "T-valid"),
    knows=("location: p, the part's nominal location", "location: the meeting place, in hand and in head coordinates",
           "height: the approach plane h = 40 mm above the part's top", "speed: 10 mm/s, so the camera keeps up (§4.8)"),
    senses=("camera", "z-force", "arm-position"),
    coupling=("closed-loop", "each servo move of hand-move-above (3-5 moves, §4.7)",
              "the fingertips are at the near point in the image and the far edge is felt"),
    section="§4.4-4.6, §7.3, appendix A",
    family=FAMILY,
)
def reach(ctx, p):
    nominal = p.get()
    r = reach_run(ctx, nominal)
    x, y, z = nominal.position
    p.set(Transform.xyz_rz(r.x, r.y, z, r.yaw))
    ctx.log(f"reach: part at x {r.x:.1f} y {r.y:.1f} yaw {r.yaw:.1f} after {r.moves} moves")
    return r
