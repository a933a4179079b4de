"""``head-horizontal``: move the stereo head left or right round the target, keeping it in view (thesis §6.4, §7.5, appendix A).

"move head left or right while keeping object in the view" (appendix A).
``view-separate`` and ``view-facing`` turn the view round the blocks with it
(§6.5, §7.5).  The steps are plain translations along the head's image-right
axis, horizontal (the head has no roll), each followed by ``head-centre``
(``head_steps``).
"""
from __future__ import annotations

from somass.modules.active.head_design import FAMILY, STEP
from somass.modules.active.head_steps import Stepped, by_shift, step_along
from somass.registry import behaviour, param


@behaviour(
    "head-horizontal",
    objective="Move the stereo head x mm sideways (horizontally, across its line of sight) in small steps, "
              "re-centring the target after each, so the view turns round the target.",
    params=(param("x", "real", doc="mm: + to the right (the head's image-right), - to the left"),),
    assumptions=("the target is in view at the start", "each step is small enough to keep it in view (§7.5)",
                 "nothing but the target is wooden"),
    uses=("head-centre", "head-move"),
    failures=("no object in view of either camera", "lost the target after turning",
              "the target did not settle in the middle of the view", "the head refuses the step",
              "moved only part of x in the steps allowed"),
    breaks=("J-valid",),
    knows=("height: steps of 20 mm to start, 4-80 mm, halved when one shifts the target over 40 px",),
    senses=("stereo-cameras",),
    coupling=("closed-loop", "a step, then head-centre's looks", "the head has moved x"),
    section="§6.4, §7.5, appendix A", family=FAMILY, level="ground",
    returns="Stepped: mm moved, steps, the last centring",
)
def head_horizontal(ctx, x: float) -> Stepped:
    return step_along(ctx, "head-horizontal", (1.0, 0.0, 0.0), float(x), by_shift, STEP)
