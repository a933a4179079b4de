"""Which box hides which: the repair of the renderer's painter's order (thesis §6.6, §6.7; docs/architecture.md §6).

The renderer (``sim.render``) fills faces far to near by the distance of
each face's centre.  That is right for the distant views of chapters 4 and
5, and wrong close up when a small box lies in front of part of a large face
whose centre is nearer: the black finger in front of the side of the block
it holds, seen from 15 cm (chapter 6's close-ups), has its face centre high
above the block's and was drawn first, so the block painted over it.

Two boxes that do not interpenetrate are separated by a face plane of one
of them (up to ``EPS`` of contact), unless only an edge-edge plane separates
them.  With the camera on one side of such a plane, nothing on the other
side can hide anything on the camera's side: a ray from the camera to a
point on its own side stays there.  So "a cannot hide b" is proved from the
planes, and where b can hide a but not a b (and their images overlap), b must
be drawn after a.  :func:`repair` checks the centre-distance order against
those constraints, face by face where the faces' images overlap, and moves
a face drawn too late to just before the face it must precede; where the old
order broke none it is returned unchanged, so every frame it drew right keeps
its bits.
"""
from __future__ import annotations

import cv2
import numpy as np

#: mm: a box touching or pressed into another by this much still counts as on the far side of its face.
EPS = 1.0
#: px²: two faces' images overlapping by less than this only touch (anti-aliased fringes along an edge).
MIN_OVERLAP = 1.0


def hides(corners: np.ndarray, rot: np.ndarray, ctr: np.ndarray, half: np.ndarray, cpos: np.ndarray) -> np.ndarray:
    """n×n: ``out[a, b]`` is True where box a may hide box b from the camera at *cpos* and b is proved unable to hide a.

    *corners* n×8×3 world corners, *rot* n×3×3 box axes (columns), *ctr* n×3 centres, *half* n×3 half sizes.
    """
    n = len(ctr)
    rel = corners[None, :, :, :] - ctr[:, None, None, :]                     # i, j, 8, 3
    local = np.einsum("ijkc,icd->ijkd", rel, rot)                           # j's corners in i's axes
    beyond_pos = (local - half[:, None, None, :]).min(axis=2) >= -EPS       # i, j, 3: j beyond i's +a face
    beyond_neg = (-local - half[:, None, None, :]).min(axis=2) >= -EPS      # j beyond i's -a face
    cam = np.einsum("ic,icd->id", cpos[None, :] - ctr, rot)                 # the camera in each box's axes
    cam_out_pos = (cam - half > 0.0)[:, None, :]                            # i, 1, 3
    cam_out_neg = (-cam - half > 0.0)[:, None, :]
    # a plane of i with j beyond it: camera beyond too -> i cannot hide j; camera on i's side -> j cannot hide i
    i_no_j = (beyond_pos & cam_out_pos).any(axis=2) | (beyond_neg & cam_out_neg).any(axis=2)
    j_no_i = (beyond_pos & ~cam_out_pos).any(axis=2) | (beyond_neg & ~cam_out_neg).any(axis=2)
    cannot = i_no_j | j_no_i.T                  # cannot[a, b]: a cannot hide b (from a's planes or from b's)
    np.fill_diagonal(cannot, True)
    return np.asarray(~cannot & cannot.T & ~np.eye(n, dtype=bool))


def _boxes_overlap(uv: np.ndarray) -> np.ndarray:
    """n×n: whether the boxes' image bounding boxes overlap (a box with a corner behind the camera overlaps all)."""
    finite = np.isfinite(uv).all(axis=(1, 2))
    lo = np.where(finite[:, None], np.nan_to_num(uv).min(axis=1), -np.inf)
    hi = np.where(finite[:, None], np.nan_to_num(uv).max(axis=1), np.inf)
    return np.asarray(((lo[:, None, :] <= hi[None, :, :] + 1.0) & (lo[None, :, :] <= hi[:, None, :] + 1.0)).all(axis=2))


def _overlap_area(a: np.ndarray, b: np.ndarray) -> float:
    """Pixels² two convex polygons (k×2) share; 0 where either is degenerate or off to infinity."""
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        return 0.0
    ha = cv2.convexHull(a.astype(np.float32))
    hb = cv2.convexHull(b.astype(np.float32))
    if len(ha) < 3 or len(hb) < 3:
        return 0.0
    area, _ = cv2.intersectConvexConvex(ha, hb)
    return float(area)


def repair(boxes_of: np.ndarray, polys: np.ndarray, corners: np.ndarray, rot: np.ndarray, ctr: np.ndarray,
           half: np.ndarray, cpos: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """The permutation of the faces to draw (*boxes_of*: each face's box, in the painter's order; *polys*:
    their image polygons, m×k×2 px) that draws no face before a face it may hide.

    Only faces whose images overlap by more than :data:`MIN_OVERLAP` px² count: faces that merely touch
    along an edge may be drawn either way (the old way keeps the old bits).  A face drawn too late is moved
    to just before the first face it must precede, until none is (or a cycle is met: then it stops).
    Where nothing needs moving the identity comes back, so the frame is the painter's to the bit.
    """
    m = len(boxes_of)
    ident = np.arange(m)
    boxes = np.unique(boxes_of)
    if len(boxes) < 2:
        return ident
    must = hides(corners[boxes], rot[boxes], ctr[boxes], half[boxes], cpos) & _boxes_overlap(uv[boxes])
    if not must.any():
        return ident
    where = {int(b): np.nonzero(boxes_of == b)[0] for b in boxes}               # each box's faces
    before: list[tuple[int, int]] = []                                           # (q, p): q must come before p
    for fi, bi in zip(*np.nonzero(must)):
        for p in where[int(boxes[fi])]:
            for q in where[int(boxes[bi])]:
                if q > p and _overlap_area(polys[p], polys[q]) > MIN_OVERLAP:
                    before.append((int(q), int(p)))
    if not before:
        return ident
    seq = list(range(m))
    for _ in range(4 * len(before) + 4):
        pos = {f: i for i, f in enumerate(seq)}
        late = [(q, p) for q, p in before if pos[q] > pos[p]]
        if not late:
            break
        q, p = late[0]
        seq.remove(q)
        seq.insert(seq.index(p), q)
    return np.asarray(seq)
