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
#: pixels: farther than MATCH_RADIUS, a blob is still taken for the block out to this, if the shift it implies puts
#: the handle's other blocks on blobs too (a knocked camera shifts every block alike, §9.2; a 2° knock is some
#: 35 px at 930 px focal length), or, with no other blocks known, if the next nearest is AMBIGUITY times as far
WIDE_RADIUS = 100.0
AMBIGUITY = 2.0
BLOCKS = 3


def find_again(blobs: list[Blob], at, scene=()) -> Blob | None:
    """The blob that is the block its handle saw at *at*: the nearest within MATCH_RADIUS, or else the one a knock
    explains best.

    A knocked camera shifts every block alike: each blob within WIDE_RADIUS is tried as the block, and the shift it
    implies is scored by how many of the other blocks of *scene* (where get-three-blocks saw them) it puts on a
    blob; the most, then the nearest, wins.  With no scene, the only blob near is taken if the next is at least
    AMBIGUITY times as far.
    """
    near = nearest(blobs, at, MATCH_RADIUS)
    if near is not None:
        return near
    a = np.asarray(at, dtype=float)
    cands = [b for b in blobs if float(np.hypot(*(np.asarray(b.centroid) - a))) <= WIDE_RADIUS]
    if not cands:
        return None
    others = [np.asarray(q, dtype=float) for q in scene if float(np.hypot(*(np.asarray(q) - a))) > 1e-6]
    if others:
        def score(b: Blob) -> tuple[int, float]:
            shift = np.asarray(b.centroid) - a
            hits = sum(1 for q in others if nearest([x for x in blobs if x is not b], q + shift, MATCH_RADIUS))
            return (-hits, float(np.hypot(*shift)))
        return min(cands, key=score)
    by = sorted(cands, key=lambda b: float(np.hypot(*(np.asarray(b.centroid) - a))))
    d = [float(np.hypot(*(np.asarray(b.centroid) - a))) for b in sorted(blobs, key=lambda b: float(
        np.hypot(*(np.asarray(b.centroid) - a))))[:2]]
    if len(d) == 1 or d[1] >= AMBIGUITY * d[0]:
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
    scene = {cam: tuple(tuple(pr[i].centroid) for pr in pairs) for i, cam in enumerate(CAMERAS)}
    for k, (ref, (lb, rb)) in enumerate(zip((b1, b2, b3), pairs), start=1):
        ref.set(BlockHandle(k, {CAMERAS[0]: tuple(lb.centroid), CAMERAS[1]: tuple(rb.centroid)}, scene))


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
        b = find_again(wood_blobs(got[cam]), block.seen[cam], block.scene.get(cam, ()))
        if b is None:
            raise ModuleFailure("find-block-stereo", f"block {block.index} is not seen in the {cam} camera "
                                                     "where get-three-blocks saw it")
        seen[cam] = block_centre(got[cam], b)
    return point(seen[CAMERAS[0]], seen[CAMERAS[1]])
