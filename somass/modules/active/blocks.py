"""Finding the two blocks in both cameras of the moving head: ``get-two-blocks-stereo``, ``choose-block`` (thesis §6.3, §6.5, §7.5).

``get-two-blocks-stereo`` is the picture-level routine of §7.5's listings
(``get-blocks``, ``get-two-blocks``) on both cameras: the wooden shapes each
camera sees, left to right.  Where a camera shows one shape for two blocks,
they are merged (occluded, §6.5); ``view-separate`` moves the head until
both cameras show two.  ``choose-block`` is the plan's "b = choose a block
;; use two cameras" (§7.5): "the choice of the block is arbitrary, for
example, the block on the left" (§6.3).  It writes chapter 5's image-space
handle (:class:`~somass.modules.stereo.views.BlockHandle`) so that ``pick``
is reused unchanged; the handle is valid only while the head stays where it
is, which ``pick`` assumes of its cameras.
"""
from __future__ import annotations

from somass.modules.active.design import CAMERAS, FAMILY, LEFT, RIGHT
from somass.modules.active.seeing import Shape, shapes
from somass.modules.stereo.views import BlockHandle
from somass.registry import ModuleFailure, behaviour, param


def look(ctx) -> dict[str, list[Shape]]:
    """The wooden shapes of a colour frame from each camera, left to right (both grabs advance the clock)."""
    return {c: shapes(ctx.camera(c).grab(colour=True)) for c in CAMERAS}


@behaviour(
    "get-two-blocks-stereo",
    objective="The wooden shapes each camera of the head sees, left to right: two blocks, or one where they "
              "are merged in that camera's view.",
    assumptions=("the blocks are the only wooden things in view",),
    failures=("no block in a camera's view",),
    knows=("size: the smallest area of a block's image",), senses=("stereo-cameras",), coupling="perception",
    section="§6.5, §7.5, figure 7-4", family=FAMILY, level="ground",
    returns="dict camera -> list of Shape, left to right",
)
def get_two_blocks_stereo(ctx) -> dict[str, list[Shape]]:
    seen = look(ctx)
    for cam, found in seen.items():
        if not found:
            raise ModuleFailure("get-two-blocks-stereo", f"no block in the {cam} camera's view")
    return seen


@behaviour(
    "choose-block",
    objective="Choose the block to pick: the left one of the two, seen apart in both cameras; write a "
              "handle on it for pick.",
    params=(param("b", "handle", "out", "the chosen block (an image-space handle, valid while the head stays)"),),
    assumptions=("both cameras see the two blocks apart (view-separate)", "the head stays where it is until "
                 "pick has the block"),
    uses=("get-two-blocks-stereo",),
    failures=("a camera does not see the two blocks apart",),
    senses=("stereo-cameras",), coupling="perception",
    section="§6.3, §7.5, appendix A", family=FAMILY,
)
def choose_block(ctx, b):
    seen = ctx.call("get-two-blocks-stereo")
    for cam in CAMERAS:
        if len(seen[cam]) != 2:
            raise ModuleFailure("choose-block", f"the {cam} camera sees {len(seen[cam])} block(s), not two apart")
    left, right = seen[LEFT][0], seen[RIGHT][0]
    b.set(BlockHandle(1, {LEFT: tuple(left.centroid), RIGHT: tuple(right.centroid)}))
