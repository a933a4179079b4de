"""Drawing a face no bigger than it is: undoing anti-aliased filling's spread (thesis §6.7; docs/architecture.md §6).

OpenCV's anti-aliased ``fillConvexPoly`` covers the pixels an outline passes
through fully and adds a soft fringe beyond them: every edge comes out about
0.7 px further out than it is (:data:`SPREAD`, by the edge's angle).  Far away
nobody minds; close up it eats 1.4 px of the gap between two blocks, a third
of the 5-pixel mating threshold (§6.7).  So with ``[camera.sensor] outline =
true`` each face is drawn with its edges moved in by their spread
(:func:`inset`), and a face too thin for that (a face seen nearly edge-on:
filling never covers less than :data:`FLOOR` px across) is drawn faint, its
colour blended over what is behind it by the share of that width it really
covers (:func:`fill`), so it adds to the picture what it covers and no more.

The numbers are measured on OpenCV's filling itself (``tests/active/
test_active_cell_close.py`` checks the result against a ray cast):

* :data:`SPREAD`: 30-px squares at 40 random sub-pixel positions each
  (numpy seed 2), turned 0, 5, 15, 30 and 45°: the area covered beyond the
  square's, per px of perimeter;
* :data:`COVERED`: 40-px slivers 0.25-3.5 px wide, a little off the
  horizontal, at 100 random positions each (numpy seed 1), inset as above:
  the px covered across them.

Inset so, the squares' spread is −0.02 ± 0.01 px at every angle and 200
random quadrilaterals 4-20 px across (numpy seed 0) spread −0.02 ± 0.02 px.
"""
from __future__ import annotations

import cv2
import numpy as np

#: px an edge spreads outwards, by its angle from the nearest image axis (degrees, 0-45).
SPREAD_ANGLE = np.array([0.0, 5.0, 15.0, 30.0, 45.0])
SPREAD = np.array([0.744, 0.697, 0.693, 0.669, 0.613])
#: px covered across an inset sliver of each true width (px): never less than about FLOOR.
WIDTH = np.array([0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0, 3.25, 3.5])
COVERED = np.array([1.818, 1.825, 1.825, 1.825, 1.832, 1.825, 1.921, 2.052, 2.275, 2.53, 2.763, 3.022, 3.273,
                    3.52])
FLOOR = 1.82
#: A face whose share is under this is not drawn at all (it would not change a grey level).
MIN_SHARE = 0.05
#: The least 1 + cos(turn) at a corner where two edges' offsets are joined by the mitre rule.
_MITRE = 0.3


def spread(edges: np.ndarray) -> np.ndarray:
    """The outward spread (px) of edges given as vectors (…×2), by their angle from the nearest image axis."""
    a = np.degrees(np.arctan2(np.abs(edges[..., 1]), np.abs(edges[..., 0]))) % 90.0
    a = np.minimum(a, 90.0 - a)
    return np.interp(a, SPREAD_ANGLE, SPREAD)


def inset(polys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Convex polygons (m×k×2, px, either winding) with each edge moved in by its spread, and each one's share.

    The share is 1 for a polygon wide enough to take its inset; for a thinner
    one (inset by at most half its width, to a line, never inside out) it is
    the share of what filling covers that the polygon really covers.
    """
    p = np.asarray(polys, dtype=float)
    if len(p) == 0:
        return p, np.ones(0)
    k = p.shape[1]
    ahead, behind = (np.arange(k) + 1) % k, (np.arange(k) - 1) % k
    nxt = p[:, ahead]
    e = nxt - p                                                              # edge k: vertex k to k+1
    area = 0.5 * np.sum(p[..., 0] * nxt[..., 1] - nxt[..., 0] * p[..., 1], axis=1)      # signed
    length = np.linalg.norm(e, axis=2)
    sign = np.where(area >= 0.0, 1.0, -1.0)[:, None, None]
    n = np.stack([-e[..., 1], e[..., 0]], axis=2) * sign                    # inward, for either winding
    n /= np.maximum(length, 1e-9)[..., None]
    width = 2.0 * np.abs(area) / np.maximum(length.sum(axis=1), 1e-9)      # a sliver's width (a square's: its side / 2)
    d = np.minimum(spread(e), (width / 2.0)[:, None])                       # m×k
    dp = d[:, behind]
    prev = n[:, behind]                                                     # the edge before each vertex
    # the vertex where the two offset edges meet: n·x = d for this edge, prev·x = dp for the one before
    det = prev[..., 0] * n[..., 1] - prev[..., 1] * n[..., 0]
    ok = np.abs(det) > 0.2
    x = np.where(ok, (dp * n[..., 1] - d * prev[..., 1]) / np.where(ok, det, 1.0), 0.0)
    y = np.where(ok, (d * prev[..., 0] - dp * n[..., 0]) / np.where(ok, det, 1.0), 0.0)
    mitre = (0.5 * (d + dp))[..., None] * (n + prev) / np.maximum(1.0 + np.sum(n * prev, axis=2), _MITRE)[..., None]
    move = np.where(ok[..., None], np.stack([x, y], axis=2), mitre)
    thin = width < WIDTH[-1]
    share = np.ones(len(p))
    share[thin] = np.clip(width[thin] / np.interp(width[thin], WIDTH, COVERED), 0.0, 1.0)
    return p + move, share


def fill(img: np.ndarray, poly: np.ndarray, colour, share: float, shift: int) -> None:
    """Fill the fixed-point polygon *poly* anti-aliased with *colour*, blended by *share* over what is there."""
    if share >= 1.0:
        cv2.fillConvexPoly(img, poly, colour, cv2.LINE_AA, shift)
        return
    h, w = img.shape[:2]
    lo = np.maximum(poly.min(axis=0) >> shift, 0) - 2
    hi = (poly.max(axis=0) >> shift) + 3
    x0, y0 = max(int(lo[0]), 0), max(int(lo[1]), 0)
    x1, y1 = min(int(hi[0]), w), min(int(hi[1]), h)
    if x1 <= x0 or y1 <= y0:
        return
    roi = img[y0:y1, x0:x1]
    drawn = roi.copy()
    cv2.fillConvexPoly(drawn, poly - np.array([x0 << shift, y0 << shift], dtype=poly.dtype), colour, cv2.LINE_AA,
                       shift)
    cv2.addWeighted(roi, 1.0 - share, drawn, share, 0.0, dst=roi)
