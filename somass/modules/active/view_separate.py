"""``view-separate``: move the head until neither camera sees the two blocks merged (thesis §6.5, figure 6-4, appendix A).

    get-blocks
    while see-one-object
        s = calculate the axis of eccentricity of the object
        d = motion in the direction according to the slope s
        head-horizontal(d); get-blocks                        (appendix A)

"When an occlusion occurs, the images of two objects merge into one.  We use
the axis of eccentricity ... to guide the move ... It tries to move left or
right so that the axis of eccentricity becomes more horizontal, and detects
when the objects separate ... Motion is then in the direction of the camera
that registers no occlusion ..., or registers a more horizontal axis of
eccentricity" (§6.5).

Which way is "according to the slope": the head swings round what it looks
at (``head-horizontal`` re-centres as it goes), so what is farther than the
fixation shifts with the head and what is nearer against it.  The farther
block is the upper end of the merged shape's axis (the cameras look down),
so the head moves towards the side that upper end leans to: a shape falling
to the left (its top to the right, axis angle < 0 with y down) sends the
head right.  A camera that sees the two apart is to that side already: the
head moves towards it.  If a move makes the guiding axis less horizontal
the direction is reversed once (the notes' "step, re-measure, reverse").
"""
from __future__ import annotations

from somass.modules.active.design import CAMERAS, FAMILY, LEFT
from somass.registry import ModuleFailure, behaviour

STEP = 40.0        #: mm: one head-horizontal move (a tenth of the verge distance: the blocks stay in view)
MAX_MOVES = 14     #: moves before the module gives up (more than a quarter turn round the blocks)
WORSE = 5.0        #: degrees: a guiding axis this much less horizontal after a move means the wrong way


def _tilt(shape) -> float:
    """How far the shape's axis of eccentricity is from the horizontal (degrees, 0 … 90)."""
    return abs(shape.axis_deg)


@behaviour(
    "view-separate",
    objective="Move the head sideways until both cameras see the two blocks apart: towards the camera that "
              "sees them apart, or the way the merged shape's axis of eccentricity turns more horizontal.",
    assumptions=("two blocks are in view of both cameras, merged in at most one shape each",
                 "a sideways move round them separates them (they are a few cm apart)"),
    uses=("get-two-blocks-stereo", "head-horizontal"),
    failures=("still merged after 14 moves", "more than two shapes in a camera"),
    knows=("size: the head's sideways step, 40 mm", "threshold: a move that turns the axis 5° the wrong way"),
    senses=("stereo-cameras",),
    coupling=("closed-loop", "each head move (look and move)", "both cameras see two blocks"),
    section="§6.5, figure 6-4, appendix A", family=FAMILY,
    returns="the head moves made",
)
def view_separate(ctx) -> int:
    seen = ctx.call("get-two-blocks-stereo")
    direction = 0.0
    guide, was = None, None
    reversed_ = False
    for moves in range(MAX_MOVES + 1):
        counts = {c: len(seen[c]) for c in CAMERAS}
        if any(n > 2 for n in counts.values()):
            cam = next(c for c in CAMERAS if counts[c] > 2)
            raise ModuleFailure("view-separate", f"the {cam} camera sees {counts[cam]} shapes, not two blocks")
        if all(n == 2 for n in counts.values()):
            return moves
        if moves == MAX_MOVES:
            break
        merged = [c for c in CAMERAS if counts[c] == 1]
        if direction == 0.0:
            clear = [c for c in CAMERAS if counts[c] == 2]
            if clear:
                direction = -1.0 if clear[0] == LEFT else 1.0
            else:
                guide = min(merged, key=lambda c: _tilt(seen[c][0]))
                direction = 1.0 if seen[guide][0].axis_deg < 0.0 else -1.0
        elif guide is not None and guide in merged and was is not None and not reversed_:
            if _tilt(seen[guide][0]) > was + WORSE:
                direction, reversed_ = -direction, True
        if guide is not None and guide in merged:
            was = _tilt(seen[guide][0])
        ctx.call("head-horizontal", direction * STEP)
        seen = ctx.call("get-two-blocks-stereo")
    still = [c for c in CAMERAS if len(seen[c]) != 2]
    raise ModuleFailure("view-separate", f"still merged in the {' and '.join(still)} camera after {MAX_MOVES} moves")
