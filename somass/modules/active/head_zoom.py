"""``head-zoom``: move the stereo head in or out along its line of sight, keeping the target in view (thesis §6.4, appendix A).

"Another motion is to zoom in or out, along the line of sight" (§6.4);
appendix A: "similar to head-vertical, but move in or out".  The lenses are
fixed 7.5 mm ones (§6.2), so zooming is *moving*: the head travels along its
own line of sight (the bisector of the two cameras'), and re-centres after
each step (``head_steps``), so it closes in on the target even when the
target is not quite on the line.  The step is kept so the target grows by
4-15 % a step (it does not shift sideways, it grows), which needs no
distance: a step is a fixed share of the way however far the target is.
"""
from __future__ import annotations

from somass.modules.active.head_design import FAMILY, ZOOM_STEP
from somass.modules.active.head_steps import Stepped, by_growth, step_along
from somass.registry import behaviour, param


@behaviour(
    "head-zoom",
    objective="Move the stereo head z mm in or out along its line of sight in small steps, re-centring the "
              "target after each (the lenses are fixed: zooming is moving).",
    params=(param("z", "real", doc="mm: + in (towards the target), - out"),),
    assumptions=("the target is in view at the start", "each step is small enough to keep it in view (§7.5)",
                 "nothing but the target is wooden", "z leaves the head in front of the target"),
    uses=("head-centre", "head-move"),
    failures=("no object in view of either camera", "lost the target after turning",
              "the target did not settle in the middle of the view", "the head refuses the step",
              "moved only part of z in the steps allowed"),
    breaks=("J-valid",),
    knows=("height: steps of 20 mm to start, 4-80 mm, kept so the target grows 4-15 % a step",),
    senses=("stereo-cameras",),
    coupling=("closed-loop", "a step, then head-centre's looks", "the head has moved z"),
    section="§6.2, §6.4, appendix A", family=FAMILY, level="ground",
    returns="Stepped: mm moved, steps, the last centring",
)
def head_zoom(ctx, z: float) -> Stepped:
    return step_along(ctx, "head-zoom", (0.0, 0.0, 1.0), float(z), by_growth, ZOOM_STEP)
