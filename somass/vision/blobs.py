"""Blobs: connected regions of a binary image with their simple properties (thesis §4.6, appendix A).

Several visual routines "find blobs with properties of" something — the hand
marker, the white fingertips (appendix A, ``find-hand-marker``,
``find-fingertips``, ``camera-track-tips``).  A blob here is an 8-connected
component (``cv2.connectedComponentsWithStats``) with its area, centroid,
bounding box and mean grey level, so each routine can state its properties
as a filter.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from somass.vision.histogram import Window


@dataclass(frozen=True)
class Blob:
    """One connected region, in full-frame pixel coordinates (x right, y down)."""

    centroid: tuple[float, float]
    area: int                           #: pixel count
    bbox: tuple[int, int, int, int]     #: (x, y, w, h)
    mean: float = 0.0                   #: mean grey level (or classifier score) inside the blob

    def as_dict(self) -> dict:
        return {"centroid": [round(self.centroid[0], 3), round(self.centroid[1], 3)], "area": self.area,
                "bbox": list(self.bbox), "mean": round(self.mean, 3)}

    def similarity(self, other: "Blob") -> float:
        """How alike two blobs are (1 identical … 0): area ratio, brightness and shape of the box.

        ``camera-track-tips`` keeps "the most similar to the previous blobs" (appendix A).
        """
        ar = min(self.area, other.area) / max(self.area, other.area, 1)
        br = 1.0 - min(abs(self.mean - other.mean) / 255.0, 1.0)
        a1 = self.bbox[2] / max(self.bbox[3], 1)
        a2 = other.bbox[2] / max(other.bbox[3], 1)
        sh = min(a1, a2) / max(a1, a2)
        return ar * br * sh


def find_blobs(mask: np.ndarray, values: np.ndarray | None = None, window: Window | None = None,
               min_area: int = 1, max_area: int | None = None) -> list[Blob]:
    """The 8-connected blobs of *mask* (non-zero = in), largest first.

    Args:
        mask: H×W binary image (the full frame, or already the window if *window* is None).
        values: grey image the blob ``mean`` is measured on (default: the mask).
        window: (x, y, w, h) to look inside; results stay in full-frame coordinates.
        min_area, max_area: keep blobs with min_area ≤ area ≤ max_area pixels.
    """
    x0 = y0 = 0
    m = mask
    vals = values
    if window is not None:
        got = clip_window(window, mask.shape)
        if got is None:
            return []
        x0, y0, x1, y1 = got
        m = mask[y0:y1, x0:x1]
        vals = values[y0:y1, x0:x1] if values is not None else None
    m8 = (m > 0).astype(np.uint8) if m.dtype != np.uint8 or m.max(initial=0) > 1 else m
    return blobs_of(m8, vals, (x0, y0), min_area, max_area)


def clip_window(window: Window, shape: tuple[int, ...]) -> tuple[int, int, int, int] | None:
    """The part (x0, y0, x1, y1; x1, y1 excluded) of *window* (x, y, w, h) inside an image of *shape*, or None."""
    H, W = shape[:2]
    x, y, w, h = (int(v) for v in window)
    x0, y0 = max(x, 0), max(y, 0)
    x1, y1 = min(x + w, W), min(y + h, H)
    if x1 <= x0 or y1 <= y0:
        return None
    return x0, y0, x1, y1


def blobs_of(m8: np.ndarray, values, origin: tuple[int, int] = (0, 0), min_area: int = 1,
             max_area: int | None = None) -> list[Blob]:
    """The blobs of the uint8 0/1 image *m8*, whose pixel (0, 0) is the frame's *origin*; largest first.

    *values* is an array the shape of *m8*, a function of a (rows, columns)
    slice pair giving that part of it (so what is costly to make is made only
    where there are blobs), or None.

    Only the bounding box of the non-zero pixels is labelled, its corner moved
    to even coordinates: OpenCV labels 2×2 blocks in raster order, so the
    labels (and the order of equal-sized blobs) are those of the whole image.
    The centroids are made as OpenCV makes them on the whole image — the
    integer sums of the coordinates over the area — from the sums it returns
    for the box, so every number is the same to the bit as labelling *m8*
    whole (``tests/vision/test_blobs_exact.py``).
    """
    bx, by, bw, bh = cv2.boundingRect(m8)
    if bw == 0 or bh == 0:
        return []
    cx0, cy0 = bx - (bx & 1), by - (by & 1)
    sub = m8[cy0:by + bh, cx0:bx + bw]
    n, labels, stats, cents = cv2.connectedComponentsWithStats(sub, connectivity=8)
    x0, y0 = origin
    out = []
    st = stats.tolist()
    ce = cents.tolist()
    for i in range(1, n):
        sx, sy, sw, sh, area = st[i]
        if area < min_area or (max_area is not None and area > max_area):
            continue
        if values is not None:
            ys, xs = slice(cy0 + sy, cy0 + sy + sh), slice(cx0 + sx, cx0 + sx + sw)
            part = values(ys, xs) if callable(values) else values[ys, xs]
            mean = float(part[labels[sy:sy + sh, sx:sx + sw] == i].mean())
        else:
            mean = 1.0
        # the box's coordinate sums, exactly (sum / area is correctly rounded and far below 2**52)
        sum_x, sum_y = round(ce[i][0] * area), round(ce[i][1] * area)
        out.append(Blob(centroid=((sum_x + area * cx0) / area + x0, (sum_y + area * cy0) / area + y0), area=area,
                        bbox=(sx + cx0 + x0, sy + cy0 + y0, sw, sh), mean=mean))
    out.sort(key=lambda b: -b.area)
    return out
