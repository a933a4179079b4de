"""Seeing the fingertips and the blocks in both cameras (thesis §5.4, chapter 8).

"The basic vision processing is similar to that described in chapter 4"
(§5.4): binary pictures and blobs.  The fingertips are the white blobs (the
hand is black, the cloth black, the wood reddish); the blocks are the
wooden blobs.  Edges of a block's outline within ±15° of the image vertical
are its vertical edges (§5.4); the others in the outline's upper part are
the top face's far edges, which ``hand-rotate-to-parallel-fixed`` aligns the
fingers with.  Pure functions of frames: the modules grab them.
"""
from __future__ import annotations

import math

import cv2
import numpy as np

from somass.modules.single.views import white
from somass.modules.stereo.design import MIN_BLOCK_AREA, MIN_TIP_AREA, WHITE_LEVEL, WOOD_CLOSING, WOOD_REDNESS
from somass.vision.blobs import Blob, find_blobs

VERTICAL_TOL = 15.0     #: degrees from the image vertical of a block's vertical edges (§5.4)
MIN_EDGE = 12.0         #: pixels: shorter outline edges are noise (§5.4: "rejected by examining their length")
OUTLINE_EPS = 2.0       #: pixels: the polygon approximating a block's outline keeps within this of it


def wood_mask(bgr: np.ndarray) -> np.ndarray:
    red = bgr[..., 2].astype(np.int16) - bgr[..., 0].astype(np.int16)
    m = (red > WOOD_REDNESS).astype(np.uint8)
    return cv2.morphologyEx(m, cv2.MORPH_CLOSE, np.ones((WOOD_CLOSING, WOOD_CLOSING), np.uint8))


def wood_blobs(bgr: np.ndarray) -> list[Blob]:
    """The blocks seen in a colour frame, left to right."""
    return sorted(find_blobs(wood_mask(bgr), min_area=MIN_BLOCK_AREA), key=lambda b: b.centroid[0])


def white_mask(bgr: np.ndarray) -> np.ndarray:
    """The white paint of a colour frame (uint8 0/1)."""
    return (white(bgr) > WHITE_LEVEL).astype(np.uint8)


def white_blobs(bgr: np.ndarray) -> list[Blob]:
    """The white blobs (fingertips) of a colour frame, largest first."""
    w = white(bgr)
    return find_blobs((w > WHITE_LEVEL).astype(np.uint8), w, min_area=MIN_TIP_AREA)


def spread(mask: np.ndarray, blob: Blob) -> float:
    """The sd (pixels) of the rows of *blob*'s pixels in *mask*: its apparent height, to sub-pixel.

    Two fingertips are the same size, so the ratio of their spreads is the inverse ratio of their distances
    from the camera (:meth:`~somass.modules.stereo.views.CameraTips.mid` uses it).
    """
    x, y, w, h = blob.bbox
    sub = mask[y:y + h, x:x + w]
    rows = np.nonzero(sub)[0]
    return float(np.std(rows)) if len(rows) > 1 else 1.0


def nearest(blobs: list[Blob], at, within: float) -> Blob | None:
    """The blob whose centroid is nearest *at*, if within *within* pixels."""
    best = min(blobs, key=lambda b: math.dist(b.centroid, at), default=None)
    return best if best is not None and math.dist(best.centroid, at) <= within else None


def outline(bgr: np.ndarray, blob: Blob) -> np.ndarray:
    """The polygon (N×2 pixels) of the wooden region *blob* is."""
    x, y, w, h = blob.bbox
    m = wood_mask(bgr)[y:y + h, x:x + w]
    contours, _ = cv2.findContours(m, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return np.zeros((0, 2))
    c = max(contours, key=cv2.contourArea)
    poly = cv2.approxPolyDP(c, OUTLINE_EPS, True).reshape(-1, 2).astype(float)
    return poly + np.array([x, y], dtype=float)


#: pixels: the three diagonals of a block's outline must meet within this of one point, and that point lie
#: within CENTRE_OFF of the centroid, or the outline is not a cube's clean hexagon and the centroid is used
DIAGONAL_MISS = 2.5
CENTRE_OFF = 6.0


def hexagon(bgr: np.ndarray, blob: Blob) -> np.ndarray | None:
    """A block's outline as six corners to sub-pixel (each edge a line fitted to its boundary pixels), or None."""
    x, y, w, h = blob.bbox
    m = wood_mask(bgr)[y:y + h, x:x + w]
    contours, _ = cv2.findContours(m, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None
    c = max(contours, key=cv2.contourArea).reshape(-1, 2).astype(float)
    poly = cv2.approxPolyDP(c.astype(np.int32).reshape(-1, 1, 2), OUTLINE_EPS, True).reshape(-1, 2).astype(float)
    if len(poly) != 6:
        return None
    at = [int(np.argmin(np.hypot(*(c - v).T))) for v in poly]
    lines = []
    n = len(c)
    for i in range(6):
        i0, i1 = at[i], at[(i + 1) % 6]
        idx = np.arange(i0, i1 if i1 > i0 else i1 + n) % n
        pts = c[idx[2:-2]] if len(idx) > 8 else c[idx]
        if len(pts) < 2:
            return None
        vx, vy, x0, y0 = cv2.fitLine(pts.astype(np.float32), cv2.DIST_L2, 0, 0.01, 0.01).ravel()
        lines.append((np.array([x0, y0], float), np.array([vx, vy], float)))
    corners = []
    for i in range(6):
        (p, d), (q, e) = lines[i - 1], lines[i]
        a = np.array([d, -e]).T
        if abs(float(np.linalg.det(a))) < 1e-6:
            return None
        t = np.linalg.solve(a, q - p)
        corners.append(p + t[0] * d)
    return np.array(corners) + np.array([x, y], dtype=float)


def block_centre(bgr: np.ndarray, blob: Blob) -> tuple[float, float]:
    """The image of a block's centre: where its outline's three long diagonals meet (else the centroid).

    A cube seen from above and aside has a hexagonal outline whose opposite corners are the ends of the cube's
    three space diagonals, and those meet at its centre: their images meet at the centre's image, in
    perspective too.  The silhouette's centroid is off that by up to a pixel, more in one camera than the
    other, as the block's yaw and place change which faces show (sd 0.55 px in x_R on stereo-cell seeds
    0-3), which is a millimetre of depth in p.
    """
    c = (float(blob.centroid[0]), float(blob.centroid[1]))
    poly = hexagon(bgr, blob)
    if poly is None:
        return c
    a_rows, b_rows = [], []
    for i in range(3):
        p, q = poly[i], poly[i + 3]
        d = q - p
        n = np.array([-d[1], d[0]]) / max(float(np.hypot(*d)), 1e-9)
        a_rows.append(n)
        b_rows.append(float(n @ p))
    a, b = np.array(a_rows), np.array(b_rows)
    x, *_ = np.linalg.lstsq(a, b, rcond=None)
    if float(np.max(np.abs(a @ x - b))) > DIAGONAL_MISS or math.dist(x, c) > CENTRE_OFF:
        return c
    return (float(x[0]), float(x[1]))


def top_edges(poly: np.ndarray, centroid) -> list[tuple[np.ndarray, np.ndarray]]:
    """The outline's edges that are the top face's far edges: long enough, not vertical, above the centroid."""
    out = []
    n = len(poly)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        d = b - a
        length = float(np.hypot(*d))
        if length < MIN_EDGE:
            continue
        off_vertical = math.degrees(math.atan2(abs(d[0]), abs(d[1])))
        if off_vertical < VERTICAL_TOL:
            continue
        if 0.5 * (a[1] + b[1]) >= centroid[1]:
            continue
        out.append((a, b))
    return sorted(out, key=lambda e: -float(np.hypot(*(e[1] - e[0]))))
