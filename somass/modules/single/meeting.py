"""The meeting: the hand and the camera come together and the camera checks it sees the hand (§4.8, §7.3).

"A predetermined position ... represented in the two robots" (§4.8): each
robot goes there in its own frame, so no transform between them is needed.
It is also where ``reach`` checks its assumption that the fingertips are big
enough in the image to track (§4.7: not with a wide-angle lens).
"""
from __future__ import annotations

import numpy as np

from somass.modules.single.design import FAMILY, MEETING
from somass.registry import ModuleFailure, behaviour


@behaviour(
    "meeting",
    objective="Bring the hand and the camera to their meeting place and check that the camera sees the hand.",
    params=(),
    assumptions=("the meeting place is known to both robots in their own frames (§4.8)",),
    uses=("hand-move-to", "head-move-to", "find-hand-marker", "find-hand"),
    failures=("the camera cannot see the hand marker", "find-fingertips: the fingertips are too small in the image"),
    requires=("hand-empty",), ensures=("camera-sees-hand",), breaks=("T-valid",),
    knows=("location: the meeting place in hand coordinates", "location: the meeting place in head coordinates"),
    senses=("camera",), coupling="blind",
    section="§4.8, §7.3, appendix A", family=FAMILY, level="ground",
)
def meeting(ctx) -> np.ndarray:
    hand = ctx.hand()
    head = ctx.head_of()
    ctx.call("hand-move-to", ctx.cell.locations.get("meeting", MEETING))
    ctx.call("head-move-to", "home")
    hand.wait()
    head.wait()
    try:
        loc = ctx.call("find-hand-marker")
    except ModuleFailure:
        raise ModuleFailure("meeting", "the camera cannot see the hand marker at the meeting place") from None
    ctx.call("find-hand")      # and the fingertips are big enough to track (§4.7: not with a wide-angle lens)
    return loc
