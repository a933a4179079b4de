"""``head-vertical``: move the stereo head up or down round the target, keeping it in view (thesis §6.3, §7.5, appendix A).

"similar to head-horizontal, but move up or down" (appendix A).  Moving up
while re-centring tilts the head down ("head-vertical moves the camera head
up and tilts it down", §7.5: the view of about 20-30° down of §6.3); moving
down turns it towards the horizontal, the side view ``view-gap`` wants.  The
steps are plain translations along the head's image-up axis (perpendicular
to the line of sight), each followed by ``head-centre`` (``head_steps``).
"""
from __future__ import annotations

from somass.modules.active.head_design import FAMILY, STEP
from somass.modules.active.head_steps import Stepped, by_shift, step_along
from somass.registry import behaviour, param


@behaviour(
    "head-vertical",
    objective="Move the stereo head y mm up or down (across its line of sight, in the vertical plane) in small "
              "steps, re-centring the target after each, so the head looks down more (up) or less (down).",
    params=(param("y", "real", doc="mm: + up (against the head's image-down axis), - down"),),
    assumptions=("the target is in view at the start", "each step is small enough to keep it in view (§7.5)",
                 "nothing but the target is wooden"),
    uses=("head-centre", "head-move"),
    failures=("no object in view of either camera", "lost the target after turning",
              "the target did not settle in the middle of the view",
              "the head refuses the step (a camera would come within 15 mm of the table)",
              "moved only part of y in the steps allowed"),
    breaks=("J-valid",),
    knows=("height: steps of 20 mm to start, 4-80 mm, halved when one shifts the target over 40 px",),
    senses=("stereo-cameras",),
    coupling=("closed-loop", "a step, then head-centre's looks", "the head has moved y"),
    section="§6.3, §6.4, §7.5, appendix A", family=FAMILY, level="ground",
    returns="Stepped: mm moved, steps, the last centring",
)
def head_vertical(ctx, y: float) -> Stepped:
    return step_along(ctx, "head-vertical", (0.0, -1.0, 0.0), float(y), by_shift, STEP)
