"""Finding the blocks in both cameras: ``get-three-blocks-stereo`` and ``find-block-stereo`` (thesis §5.4, §7.4).

"By using the left-of, right-of relations amongst the blocks, we can match
which blocks in the left image correspond to which blocks in the right
image" (§5.4).  The three blocks lie in a line across both views, so the
k-th block from the left in one image is the k-th in the other.  The
picture-level ``get-three-blocks`` of figure 7-4 (the three largest objects
of one picture, ``somass.modules.visual_routines``) is run on each camera;
this module, the thesis's ``get-three-blocks(b1, b2, b3)`` of §7.4, pairs
them and writes image-space handles
(:class:`~somass.modules.stereo.views.BlockHandle`) into b1-b3, not
locations.  It has the longer name because the one-picture routine holds
the short one (§7.1: a longer name marks a variant).
"""
from __future__ import annotations

import numpy as np

from somass.modules.stereo.design import CAMERAS, FAMILY
from somass.modules.stereo.devices import frames
from somass.modules.stereo.seeing import block_centre, nearest, wood_blobs
from somass.modules.stereo.views import BlockHandle, point
from somass.registry import ModuleFailure, behaviour, param
from somass.vision.blobs import Blob

#: pixels: a block found again is within this of where its handle saw it (the blocks do not move until
#: picked; the image noise is a pixel or two, and the nearest other block is some 60 px away)
MATCH_RADIUS = 25.0
#: pixels: farther than MATCH_RADIUS, a blob is still taken for the block out to this, if it is the only one near:
#: the next nearest is at least AMBIGUITY times as far (a knocked camera shifts every block alike, §9.2; the
#: blocks lie 85 mm or more apart, some 60 px or more in either image)
WIDE_RADIUS = 70.0
AMBIGUITY = 2.0
BLOCKS = 3


def find_again(blobs: list[Blob], at) -> Blob | None:
    """The blob that is the block its handle saw at *at*: the nearest within MATCH_RADIUS, or the only one near."""
    near = nearest(blobs, at, MATCH_RADIUS)
    if near is not None:
        return near
    by = sorted(blobs, key=lambda b: float(np.hypot(b.centroid[0] - at[0], b.centroid[1] - at[1])))
    if not by:
        return None
    d = [float(np.hypot(b.centroid[0] - at[0], b.centroid[1] - at[1])) for b in by[:2]]
    if d[0] <= WIDE_RADIUS and (len(d) == 1 or d[1] >= AMBIGUITY * d[0]):
        return by[0]
    return None


def match(left: list, right: list, n: int = BLOCKS) -> list[tuple]:
    """Pair the objects of two cameras by left-to-right order (§5.4); both lists must hold *n*.

    The objects need only a ``centroid`` (x, y).
    """
    for cam, objs in (("left", left), ("right", right)):
        if len(objs) != n:
            raise ModuleFailure("get-three-blocks-stereo", f"saw {len(objs)} block(s) in the {cam} camera, "
                                                           f"expected {n}")
    return list(zip(sorted(left, key=lambda b: b.centroid[0]), sorted(right, key=lambda b: b.centroid[0])))


@behaviour(
    "get-three-blocks-stereo",
    objective="Find the three blocks in both cameras and match them left to right; write a handle on each.",
    params=(param("b1", "handle", "out", "the leftmost block in both images"),
            param("b2", "handle", "out", "the middle block"),
            param("b3", "handle", "out", "the rightmost block")),
    assumptions=("three blocks lie apart, in a line across both views, in the same left-to-right order in each",
                 "nothing else wooden is in view", "the cameras do not move afterwards"),
    uses=("get-three-blocks",),
    failures=("not three blocks in a camera",),
    senses=("stereo-cameras",), coupling="perception",
    section="§5.4, §7.4, appendix A", family=FAMILY,
)
def get_three_blocks_stereo(ctx, b1, b2, b3):
    got = frames(ctx)
    seen = {}
    for cam in CAMERAS:
        try:
            seen[cam] = list(ctx.call("get-three-blocks", got[cam], None))
        except ModuleFailure as exc:
            raise ModuleFailure("get-three-blocks-stereo", f"in the {cam} camera: {exc}") from None
    pairs = match(seen[CAMERAS[0]], seen[CAMERAS[1]])
    for k, (ref, (lb, rb)) in enumerate(zip((b1, b2, b3), pairs), start=1):
        ref.set(BlockHandle(k, {CAMERAS[0]: tuple(lb.centroid), CAMERAS[1]: tuple(rb.centroid)}))


@behaviour(
    "find-block-stereo",
    objective="Find a block again in both cameras: the wooden blob nearest where its handle saw it (or, a "
              "little farther, the only one near there); the image of its centre in each (where its outline's "
              "diagonals meet, else its centroid).",
    params=(param("block", "value", doc="BlockHandle"),),
    assumptions=("the block has not moved since its handle was made",
                 "the cameras have moved, if at all, less than the blocks lie apart in the images"),
    failures=("the block is not seen in both cameras",),
    knows=("threshold: how far a block may be from its handle in the image",), senses=("stereo-cameras",),
    coupling="perception", section="§5.4, §7.4", family=FAMILY, level="ground",
    returns="(x_L, x_R, y_L, y_R) of the block's centre",
)
def find_block_stereo(ctx, block: BlockHandle) -> np.ndarray:
    if not isinstance(block, BlockHandle):
        raise ModuleFailure("find-block-stereo", f"{block!r} is not a block handle from get-three-blocks")
    got = frames(ctx)
    seen = {}
    for cam in CAMERAS:
        b = find_again(wood_blobs(got[cam]), block.seen[cam])
        if b is None:
            raise ModuleFailure("find-block-stereo", f"block {block.index} is not seen in the {cam} camera "
                                                     "where get-three-blocks saw it")
        seen[cam] = block_centre(got[cam], b)
    return point(seen[CAMERAS[0]], seen[CAMERAS[1]])
