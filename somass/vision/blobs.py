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
        H, W = mask.shape[:2]
        x, y, w, h = (int(v) for v in window)
        x0, y0 = max(x, 0), max(y, 0)
        x1, y1 = min(x + w, W), min(y + h, H)
        if x1 <= x0 or y1 <= y0:
            return []
        m = mask[y0:y1, x0:x1]
        vals = values[y0:y1, x0:x1] if values is not None else None
    m8 = (m > 0).astype(np.uint8) if m.dtype != np.uint8 or m.max(initial=0) > 1 else m
    n, labels, stats, cents = cv2.connectedComponentsWithStats(m8, connectivity=8)
    out = []
    for i in range(1, n):
        area = int(stats[i, cv2.CC_STAT_AREA])
        if area < min_area or (max_area is not None and area > max_area):
            continue
        bx, by, bw, bh = (int(stats[i, j]) for j in (cv2.CC_STAT_LEFT, cv2.CC_STAT_TOP, cv2.CC_STAT_WIDTH, cv2.CC_STAT_HEIGHT))
        if vals is not None:
            sub = labels[by:by + bh, bx:bx + bw] == i
            mean = float(vals[by:by + bh, bx:bx + bw][sub].mean())
        else:
            mean = 1.0
        out.append(Blob(centroid=(float(cents[i, 0]) + x0, float(cents[i, 1]) + y0), area=area,
                        bbox=(bx + x0, by + y0, bw, bh), mean=mean))
    out.sort(key=lambda b: -b.area)
    return out
