"""Single-camera behavioural modules (thesis §4.4-4.6, §7.3, appendix A).

``reach`` replaces ``zpatget`` in a SOMASS plan (§4.8): instead of sweeping
the part to a known place, it looks for it and moves the hand to where it
really is, and updates the plan's location so that ``zget`` picks it there.
The exact meaning of every argument is in ``docs/module-arguments.md``.
"""
from __future__ import annotations

from somass.registry import NotImplementedYet, behaviour, param


@behaviour(
    "reach",
    objective="Move the hand to the nominal position of part p, locate the part with the camera, "
              "then move the hand to it; update p to where the part really is.",
    params=(param("p", "transform", "inout", "the part's nominal location; updated to its observed location"),),
    assumptions=("the part lies within ±30 mm and ±15° of p (§4.8)",
                 "the camera can see the hand at the meeting place",
                 "the part stands out from the dark table"),
    uses=("meeting", "head-follow-hand-to", "find-part", "hand-approach"),
    failures=("meeting: the camera cannot see the hand marker",
              "find-part: no good edge below the hand in 3 tries"),
    section="§4.4-4.6, §7.3, appendix A",
    family="single",
)
def reach(ctx, p):
    raise NotImplementedYet("reach")
