"""Frame differencing: what changed between two pictures (thesis §4.5, §4.6, §7.3).

``head-follow`` "is based on finding the difference between two successive
images" and centres the view on "the part of the image that has changed"
(§4.5); ``find-moving`` "uses the difference between successive images to
detect a moving object", assuming nothing else moves (§7.3).  ``find-hand``
takes the difference of two pictures with only the fingers in different
positions (§4.6) to locate the fingertips.  ``subtract-pictures`` is the
difference itself.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from somass.vision.blobs import Blob, find_blobs
from somass.vision.histogram import Window


def subtract_pictures(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a − b| per pixel, 8-bit (``subtract-pictures``, appendix A); colour frames are compared in grey."""
    if a.shape != b.shape:
        raise ValueError(f"subtract-pictures: the pictures differ in size, {a.shape} and {b.shape}")
    if a.ndim == 3:
        a = cv2.cvtColor(a, cv2.COLOR_BGR2GRAY)
        b = cv2.cvtColor(b, cv2.COLOR_BGR2GRAY)
    return cv2.absdiff(a, b)


@dataclass(frozen=True)
class Motion:
    """Where the picture changed (``find-moving``)."""

    centroid: tuple[float, float]        #: centroid of all changed pixels
    area: int                            #: number of changed pixels
    bbox: tuple[int, int, int, int]      #: (x, y, w, h) around them
    blobs: tuple[Blob, ...]              #: the changed regions, largest first

    def as_dict(self) -> dict:
        return {"centroid": [round(self.centroid[0], 3), round(self.centroid[1], 3)], "area": self.area,
                "bbox": list(self.bbox), "blobs": [b.as_dict() for b in self.blobs]}


def changed(diff: np.ndarray, level: int = 30, open_size: int = 3) -> np.ndarray:
    """Binary mask of pixels whose difference exceeds *level*, with specks of sensor noise opened away.

    The opening is done only on the box round the pixels above *level*,
    grown by the opening's reach: an opening by a symmetric square never
    sets a pixel that was not set, and inside the grown box every pixel sees
    the neighbours (or the image border) it sees in the whole frame, so the
    mask is the whole frame's to the bit (``tests/vision/test_blobs_exact.py``).
    """
    _, m = cv2.threshold(diff, level, 1, cv2.THRESH_BINARY)
    if open_size > 1:
        x, y, w, h = cv2.boundingRect(m)
        if w == 0 or h == 0:
            return m
        r = 2 * (open_size // 2) + 1        # erosion then dilation: twice the kernel's half, and one
        H, W = m.shape[:2]
        x0, y0, x1, y1 = max(x - r, 0), max(y - r, 0), min(x + w + r, W), min(y + h + r, H)
        out = np.zeros_like(m)
        out[y0:y1, x0:x1] = cv2.morphologyEx(m[y0:y1, x0:x1], cv2.MORPH_OPEN, np.ones((open_size, open_size), np.uint8))
        return out
    return m


def find_moving(a: np.ndarray, b: np.ndarray, level: int = 30, min_area: int = 20,
                window: Window | None = None, open_size: int = 3) -> Motion | None:
    """What moved between frames *a* and *b* (``find-moving``, §4.5, §7.3), or None if nothing did.

    Args:
        a, b: two frames of the same size (grey or colour).
        level: grey-level change that counts as motion (above sensor noise).
        min_area: changed regions smaller than this are noise.
        window: look only inside (x, y, w, h).
        open_size: size of the morphological opening that removes single-pixel flicker.
    """
    d = subtract_pictures(a, b)
    m = changed(d, level, open_size)
    blobs = find_blobs(m, d, window=window, min_area=min_area)
    if not blobs:
        return None
    area = sum(bl.area for bl in blobs)
    cx = sum(bl.centroid[0] * bl.area for bl in blobs) / area
    cy = sum(bl.centroid[1] * bl.area for bl in blobs) / area
    x0 = min(bl.bbox[0] for bl in blobs)
    y0 = min(bl.bbox[1] for bl in blobs)
    x1 = max(bl.bbox[0] + bl.bbox[2] for bl in blobs)
    y1 = max(bl.bbox[1] + bl.bbox[3] for bl in blobs)
    return Motion(centroid=(cx, cy), area=area, bbox=(x0, y0, x1 - x0, y1 - y0), blobs=tuple(blobs))
