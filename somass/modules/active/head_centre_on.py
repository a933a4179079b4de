"""``head-centre-on``: ``head-centre`` on a target the caller chooses (thesis §6.8, §7.1, §7.5).

``head-centre`` keeps the aggregate of the wooden shapes in the middle of
the view; "in some circumstances, when we want to focus on a particular
object ... we choose to track the object that is most similar (in shape) to
the previous target" (§6.8), and ``view-closeup`` moves "closer to the block
in the hand" (§6.3).  This variant (§7.1: a longer name marks a variant)
takes the target as a :class:`~somass.modules.active.head_look.Focus`: a
value that finds it in each camera's frame, looked for afresh after every
turn.  Not callable from a plan (a focus is an internal value).
"""
from __future__ import annotations

from somass.modules.active.head_centre import Centred, centre
from somass.modules.active.head_design import FAMILY
from somass.modules.active.head_look import Focus
from somass.registry import behaviour, param


@behaviour(
    "head-centre-on",
    objective="Pan and tilt the stereo head until the caller's target is in the middle of the view.",
    params=(param("focus", "value", doc="a Focus: locate(camera, frame) -> the target's Sight there, or None"),),
    assumptions=("the target is in view of at least one camera", "the head is still",
                 "the focus finds the same thing after a turn"),
    uses=("head-rotate",),
    failures=("no object in view of either camera", "lost the target after turning",
              "the target did not settle in the middle of the view"),
    breaks=("J-valid",),
    knows=("gain: a first guess of the pixels per degree of turn (10), refined by each turn",
           "threshold: centred within 1.2 % of the width; at most 10 turns of at most 15°"),
    senses=("stereo-cameras",),
    coupling=("closed-loop", "look and move, a stereo look per turn", "the target is centred"),
    section="§6.3, §6.8, §7.1, §7.5", family=FAMILY, level="ground",
    returns="Centred: the turns made, the offsets found first and left (px), the gain (px/°)",
)
def head_centre_on(ctx, focus: Focus) -> Centred:
    return centre(ctx, "head-centre-on", focus)
