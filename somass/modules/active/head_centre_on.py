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

from somass.modules.active.head_centre import LOOP_SPEC, Centred, centre
from somass.modules.active.head_look import Focus
from somass.registry import behaviour, param


@behaviour(
    "head-centre-on",
    objective="Pan and tilt the stereo head until the caller's target is in the middle of the view.",
    params=(param("focus", "value", doc="a Focus: locate(camera, frame) -> the target's Sight there, or None"),),
    assumptions=("the target is in view of at least one camera", "the head is still",
                 "the focus finds the same thing after a turn"),
    **LOOP_SPEC,
    section="§6.3, §6.8, §7.1, §7.5",
)
def head_centre_on(ctx, focus: Focus) -> Centred:
    return centre(ctx, "head-centre-on", focus)
