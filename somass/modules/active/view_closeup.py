"""``view-closeup``: centre on the block in the hand and move in until it looks big enough (thesis §6.3, appendix A).

    ;; move head closer until area of the block in hand > a
    b = choose the block in hand; head-centre
    while b.area < a: head-zoom(dr)                           (appendix A)

"The camera head adjusts its view by centering and zooming to get both
blocks in its field of view with a reasonable size (view-closeup).  It does
this by moving closer to the block in the hand while monitoring its area"
(§6.3).  The block in the hand is the higher shape in each image (§5.4);
between zoom steps it is followed as the most similar shape near where it
was (§6.8), the head re-centring on it.  The zoom stops early if the block on
the table would leave a camera's view: both must stay in it for the mating.
"""
from __future__ import annotations

from somass.modules.active.design import CAMERAS, FAMILY
from somass.modules.active.tracking import Track, follow
from somass.registry import ModuleFailure, behaviour

#: pixels: "a is a constant": the held block's area in each image that is close enough for the mating
#: (a 40 mm block some 30 cm away at 600 px focal length, its image about 80 px across)
AREA = 5000.0
STEP = 40.0         #: mm: one zoom move ("dr is a small movement")
MAX_MOVES = 14
#: pixels: a block whose outline comes this near the image border is about to leave the view
BORDER = 12


def _held(found) -> Track:
    return Track(min(found, key=lambda s: s.centroid[1]))


def _inside(shape, size) -> bool:
    x, y, w, h = shape.bbox
    return x > BORDER and y > BORDER and x + w < size[0] - BORDER and y + h < size[1] - BORDER


@behaviour(
    "view-closeup",
    objective="Centre the head on the block in the hand and move in until its area in both cameras reaches a "
              "constant, keeping the block on the table in view.",
    assumptions=("the hand holds a block above the other, both in view of both cameras (pick)",),
    uses=("get-two-blocks-stereo", "head-centre", "head-zoom"),
    failures=("the two blocks are not seen apart", "lost the block in the hand", "the area is not reached "
                                                                                    "in 14 moves"),
    knows=("size: the held block's area to reach", "size: the zoom step, 40 mm"),
    senses=("stereo-cameras",),
    coupling=("closed-loop", "each zoom move", "the held block's area reaches the constant"),
    section="§6.3, appendix A", family=FAMILY,
    returns="the zoom moves made",
)
def view_closeup(ctx) -> int:
    seen = ctx.call("get-two-blocks-stereo")
    tracks = {}
    for cam in CAMERAS:
        if len(seen[cam]) < 2:
            raise ModuleFailure("view-closeup", f"the {cam} camera does not see the two blocks apart")
        tracks[cam] = _held(seen[cam])
    for moves in range(MAX_MOVES + 1):
        ctx.call("head-centre")
        seen = ctx.call("get-two-blocks-stereo")
        for cam in CAMERAS:
            t = follow(tracks[cam], seen[cam], None)
            if t is None:
                raise ModuleFailure("view-closeup", f"lost the block in the hand in the {cam} camera")
            tracks[cam] = t
        if min(tracks[c].shape.area for c in CAMERAS) >= AREA:
            return moves
        size = ctx.camera(CAMERAS[0]).size
        if any(len(seen[c]) < 2 or not all(_inside(s, size) for s in seen[c]) for c in CAMERAS):
            return moves          # closer would lose the block on the table: this is as close as it gets
        if moves == MAX_MOVES:
            break
        ctx.call("head-zoom", STEP)
    raise ModuleFailure("view-closeup", f"the block in the hand is still under {AREA:g} px after {MAX_MOVES} moves")
