"""Seeing the blocks from the moving head: shapes, their axes, edges and the gap between them (thesis §6.5-§6.8, chapter 8).

The image processing "extracts the outlines of the objects" (figure 6-2).
A shape is one wooden region of a colour frame (the stereo family's wood
mask: the blocks are chapter 5's): its centroid and area, the axis of
eccentricity of its second moments (Ballard and Brown 1982, p. 255; §6.5),
and the polygon of its outline, whose edges are the block's edges: vertical
ones (within ±15° of the image vertical, §5.4), bottom ones (below the
centroid, not vertical: figure 6-6) and top ones.  The gap (§6.7) is the
dark run between the block in the hand and the block below it, read down the
columns of a small window.  Pure functions of frames: the modules grab them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from somass.modules.active.design import MIN_EDGE, MIN_SHAPE_AREA, OUTLINE_EPS, VERTICAL_TOL
from somass.modules.stereo.design import WOOD_REDNESS
from somass.modules.stereo.seeing import wood_mask

#: (x, y, w, h) pixels
Window = tuple[int, int, int, int]

#: A column of a gap window counts only if it crosses wood above and below the dark run, each at least this
#: many pixels (a ragged outline pixel is not a block).
GAP_WOOD_RUN = 2


@dataclass(frozen=True, eq=False)
class Shape:
    """One wooden region of a frame (full-frame pixels, y down)."""

    centroid: tuple[float, float]
    area: float
    bbox: tuple[int, int, int, int]
    outline: np.ndarray                 #: N×2 polygon of the outline
    mu: tuple[float, float, float]      #: central second moments (μ20, μ02, μ11) per unit area

    @property
    def axis_deg(self) -> float:
        """The axis of eccentricity (the major principal axis), degrees from the image x axis, in (-90, 90].

        Positive is clockwise on the screen (y down): the axis falls to the right.
        """
        m20, m02, m11 = self.mu
        a = 0.5 * math.degrees(math.atan2(2.0 * m11, m20 - m02))
        return a if a > -90.0 else a + 180.0

    @property
    def elongation(self) -> float:
        """The ratio of the principal axes of inertia, ≥ 1 (§6.5: "a measure of elongation")."""
        m20, m02, m11 = self.mu
        root = math.sqrt(max(0.0, (m20 - m02) ** 2 + 4.0 * m11 * m11))
        l1, l2 = 0.5 * (m20 + m02 + root), 0.5 * (m20 + m02 - root)
        return math.sqrt(l1 / max(l2, 1e-9))

    @property
    def top(self) -> float:
        return float(self.bbox[1])

    @property
    def bottom(self) -> float:
        return float(self.bbox[1] + self.bbox[3])

    def edges(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """The outline's edges (start, end) at least :data:`MIN_EDGE` long, in the outline's order."""
        p = self.outline
        out = []
        for i in range(len(p)):
            a, b = p[i], p[(i + 1) % len(p)]
            if float(np.hypot(*(b - a))) >= MIN_EDGE:
                out.append((a, b))
        return out

    def segments(self) -> np.ndarray:
        """The edges as an N×4 array (x₀, y₀, x₁, y₁), for the shape attractor (§8.6)."""
        return np.array([(*a, *b) for a, b in self.edges()], dtype=float).reshape(-1, 4)

    def similarity(self, other: "Shape") -> float:
        """How alike two shapes are, 1 (the same) … 0: area ratio times the ratio of their elongations (§6.8)."""
        ar = min(self.area, other.area) / max(self.area, other.area, 1.0)
        el = min(self.elongation, other.elongation) / max(self.elongation, other.elongation)
        return ar * el


def off_vertical(a: np.ndarray, b: np.ndarray) -> float:
    """Degrees between the segment a-b and the image vertical."""
    d = b - a
    return math.degrees(math.atan2(abs(d[0]), abs(d[1])))


def slope_deg(a: np.ndarray, b: np.ndarray) -> float:
    """The direction of the line a-b, degrees from the image x axis in (-90, 90] (a line has no sense)."""
    d = b - a
    s = math.degrees(math.atan2(d[1], d[0]))
    s = (s + 90.0) % 180.0 - 90.0
    return 90.0 if s == -90.0 else s


def vertical_edges(shape: Shape) -> list[tuple[np.ndarray, np.ndarray]]:
    """The edges within ±:data:`VERTICAL_TOL` of the image vertical, longest first (§5.4)."""
    out = [e for e in shape.edges() if off_vertical(*e) < VERTICAL_TOL]
    return sorted(out, key=lambda e: -float(np.hypot(*(e[1] - e[0]))))


def bottom_edges(shape: Shape) -> list[tuple[np.ndarray, np.ndarray]]:
    """The outline's edges below the centroid that are not vertical, longest first (figure 6-6)."""
    cy = shape.centroid[1]
    out = [e for e in shape.edges() if off_vertical(*e) >= VERTICAL_TOL and 0.5 * (e[0][1] + e[1][1]) > cy]
    return sorted(out, key=lambda e: -float(np.hypot(*(e[1] - e[0]))))


def top_edges(shape: Shape) -> list[tuple[np.ndarray, np.ndarray]]:
    """The outline's edges above the centroid that are not vertical, longest first."""
    cy = shape.centroid[1]
    out = [e for e in shape.edges() if off_vertical(*e) >= VERTICAL_TOL and 0.5 * (e[0][1] + e[1][1]) < cy]
    return sorted(out, key=lambda e: -float(np.hypot(*(e[1] - e[0]))))


def _clip(window: Window, shape: tuple[int, ...]) -> Window | None:
    H, W = shape[:2]
    x, y, w, h = (int(round(v)) for v in window)
    x0, y0, x1, y1 = max(x, 0), max(y, 0), min(x + w, W), min(y + h, H)
    if x1 <= x0 or y1 <= y0:
        return None
    return x0, y0, x1 - x0, y1 - y0


def shapes(bgr: np.ndarray, window: Window | None = None, min_area: float = MIN_SHAPE_AREA) -> list[Shape]:
    """The wooden regions of a colour frame (or of *window* of it, or of a frame grabbed as that window).

    *bgr* is either the full frame (then *window* selects part of it) or already the window's pixels, with
    *window* saying where they are: the shapes are in full-frame coordinates either way.
    """
    x0 = y0 = 0
    img = bgr
    if window is not None:
        x0, y0 = int(window[0]), int(window[1])
        if bgr.shape[0] > window[3] or bgr.shape[1] > window[2]:   # a full frame: cut the window out
            c = _clip(window, bgr.shape)
            if c is None:
                return []
            x0, y0 = c[0], c[1]
            img = bgr[c[1]:c[1] + c[3], c[0]:c[0] + c[2]]
    mask = wood_mask(img)
    n, labels, stats, cents = cv2.connectedComponentsWithStats(mask, connectivity=8)
    out = []
    for i in range(1, n):
        area = float(stats[i, cv2.CC_STAT_AREA])
        if area < min_area:
            continue
        bx, by, bw, bh = (int(stats[i, j]) for j in (cv2.CC_STAT_LEFT, cv2.CC_STAT_TOP, cv2.CC_STAT_WIDTH,
                                                     cv2.CC_STAT_HEIGHT))
        sub = (labels[by:by + bh, bx:bx + bw] == i).astype(np.uint8)
        m = cv2.moments(sub, binaryImage=True)
        mu = (m["mu20"] / m["m00"], m["mu02"] / m["m00"], m["mu11"] / m["m00"])
        contours, _ = cv2.findContours(sub, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        c = max(contours, key=cv2.contourArea)
        poly = cv2.approxPolyDP(c, OUTLINE_EPS, True).reshape(-1, 2).astype(float) + (bx + x0, by + y0)
        out.append(Shape((float(cents[i, 0]) + x0, float(cents[i, 1]) + y0), area, (bx + x0, by + y0, bw, bh),
                         poly, mu))
    return sorted(out, key=lambda s: s.centroid[0])


def aggregate(found: list[Shape]) -> tuple[float, float]:
    """The area-weighted centroid of several shapes: what is tracked when more than one object is (§6.8)."""
    a = sum(s.area for s in found)
    return (sum(s.centroid[0] * s.area for s in found) / a, sum(s.centroid[1] * s.area for s in found) / a)


def gap_rows(bgr: np.ndarray, window: Window | None = None) -> float | None:
    """The gap in pixels between an upper and a lower wooden region, down the columns of *window*.

    Per column, the dark run between the lowest wood of the upper region and the highest wood of the lower
    one; the median over the columns that cross both.  0 where the two regions touch (a column of wood
    straight through); None when no column crosses two regions (the window does not straddle the gap).
    *bgr* is the full frame or already the window's pixels (as :func:`shapes`).
    """
    img = bgr
    if window is not None and (bgr.shape[0] > window[3] or bgr.shape[1] > window[2]):
        c = _clip(window, bgr.shape)
        if c is None:
            return None
        img = bgr[c[1]:c[1] + c[3], c[0]:c[0] + c[2]]
    m = wood_mask(img) > 0
    gaps = []
    touching = 0
    for col in m.T:
        idx = np.flatnonzero(col)
        if idx.size < 2 * GAP_WOOD_RUN:
            continue
        runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
        runs = [r for r in runs if r.size >= GAP_WOOD_RUN]
        if len(runs) >= 2:
            gaps.append(float(runs[1][0] - runs[0][-1] - 1))
        elif len(runs) == 1 and runs[0][0] <= 1 and runs[0][-1] >= col.size - 2:
            touching += 1          # wood from top to bottom of the window: the blocks meet here
    if not gaps and not touching:
        return None
    if touching > len(gaps):
        return 0.0
    return float(np.median(gaps))


def band(bgr: np.ndarray, upper: Shape, lower: Shape) -> float | None:
    """The dark band between *upper* and *lower* (pixels), the median down the columns both span.

    Per column, from the lowest wood of the upper shape's rows to the highest wood of the lower shape's
    rows; None when the two share no column.  Read from the frame's wood mask, not the outlines' polygons,
    so it is good to a pixel.
    """
    x0 = max(upper.bbox[0], lower.bbox[0]) + 2
    x1 = min(upper.bbox[0] + upper.bbox[2], lower.bbox[0] + lower.bbox[2]) - 2
    if x1 <= x0:
        return None
    y0, y1 = upper.bbox[1], lower.bbox[1] + lower.bbox[3]
    m = wood_mask(bgr[y0:y1, x0:x1]) > 0
    split = int(round(0.5 * (upper.bottom + lower.top))) - y0
    out = []
    for col in m.T:
        up = np.flatnonzero(col[:max(split, 0)])
        lo = np.flatnonzero(col[max(split, 0):])
        if up.size and lo.size:
            out.append(float(lo[0] + split - up[-1] - 1))
    return float(np.median(out)) if out else None


#: Degrees: consecutive outline edges within this of each other's direction are one edge of the block (the
#: polygon approximation splits a long edge where the wood's grain notches it).
COLLINEAR = 12.0


def _chain(p: np.ndarray, start: int, step: int) -> tuple[np.ndarray, np.ndarray] | None:
    """The edge from vertex *start* along the polygon in direction *step*, merging nearly collinear pieces."""
    n = len(p)
    a = p[start]
    j = (start + step) % n
    d0 = p[j] - a
    if float(np.hypot(*d0)) < 1e-9:
        return None
    while True:
        k = (j + step) % n
        if k == start:
            break
        d1 = p[k] - p[j]
        if float(np.hypot(*d1)) < 1e-9:
            j = k
            continue
        ang = abs(math.degrees(math.atan2(d0[0] * d1[1] - d0[1] * d1[0], d0 @ d1)))
        if ang > COLLINEAR:
            break
        j = k
        d0 = p[j] - a
    return a, p[j]


def bottom_pair(shape: Shape) -> list[tuple[np.ndarray, np.ndarray]]:
    """The block's bottom edges: the two outline edges that meet at its lowest corner, longest first.

    A cube seen from above shows its two front bottom edges meeting at the lowest point of its outline (a
    face turned square to the camera shows one, level).  Only edges that are not vertical count.
    """
    p = shape.outline
    if len(p) < 3:
        return []
    low = int(np.argmax(p[:, 1]))
    out = []
    for step in (1, -1):
        e = _chain(p, low, step)
        if e is not None and off_vertical(*e) >= VERTICAL_TOL and float(np.hypot(*(e[1] - e[0]))) >= MIN_EDGE:
            out.append(e)
    return sorted(out, key=lambda e: -float(np.hypot(*(e[1] - e[0]))))


#: Darkness (0 wood … 1 cloth) a row of a gap window must reach to belong to the gap's dark band.
BAND_DARK = 0.1


def gap_band(bgr: np.ndarray) -> float | None:
    """The gap in a small window straddling it, in pixels to a fraction: the dark band's integrated darkness.

    Each row's wood-ness is its mean redness (red minus blue, what ``wood_mask`` thresholds) over the
    window's columns, so the wood's grain averages out; a row's darkness is how far it falls short of its
    block's wood level (the median of that block's rows in the window).  The band is the run of dark rows round the darkest one
    between the upper and the lower wood, and its width is the sum of their darkness: an anti-aliased edge
    counts for the share of it that is dark, so the width is good to a fraction of a pixel, where the
    binary mask (closed by 3 × 3 to join the grain) fills a gap of 2 px.  None unless the window has wood at
    its top and at its bottom (both blocks in it).
    """
    red = bgr[..., 2].astype(np.float32) - bgr[..., 0].astype(np.float32)
    r = red.mean(axis=1)
    wood = float(np.percentile(r, 90))
    if wood < 2.0 * WOOD_REDNESS:
        return None
    is_wood = r > 0.5 * wood
    n = len(r)
    edge = max(2, n // 8)
    if not is_wood[:edge].any() or not is_wood[-edge:].any():
        return None
    top = int(np.flatnonzero(is_wood[:edge])[0])
    bottom = n - edge + int(np.flatnonzero(is_wood[-edge:])[-1])
    k = top + int(np.argmin(r[top:bottom + 1]))
    # each block's wood its own level (the median of its rows): the two faces are lit differently, and the
    # dimmer one's rows measured against the brighter one's level counted 0.1-0.2 each (diagnosis seed 205:
    # 4.8 px read where the blocks were 0.5 mm, 1 px, apart)
    up, lo = r[top:k][is_wood[top:k]], r[k + 1:bottom + 1][is_wood[k + 1:bottom + 1]]
    lu = float(np.median(up)) if up.size else wood
    ll = float(np.median(lo)) if lo.size else wood
    level = np.where(np.arange(n) < k, lu, ll)
    level[k] = 0.5 * (lu + ll)
    d = np.clip((level - r) / level, 0.0, 1.0)
    if d[k] < BAND_DARK:
        return 0.0
    i = j = k
    while i > top and d[i - 1] >= BAND_DARK:
        i -= 1
    while j < bottom and d[j + 1] >= BAND_DARK:
        j += 1
    return float(d[i:j + 1].sum())
