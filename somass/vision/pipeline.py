"""The visual pipeline of chapter 8: threshold, scan, trace, attributes, corners (thesis §8, §8.7).

"An image is acquired and segmented by global thresholding.  Then it is
scanned to find objects and the boundaries of the objects are traced.  From
the boundary lists the attributes of the objects are computed … The corners
of objects are found and linked together by straight lines" (chapter 8
introduction).  :func:`analyse` does exactly that and returns a
:class:`Scene`; it is what ``get-blocks`` and ``somass vision`` run.

The histogram is subsampled (step 2 by default, §8.7), and a threshold can
be passed in to skip its computation in a tight loop, as the thesis did when
tracking fingertips (§8.7).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from somass.vision.attributes import Attributes, attributes
from somass.vision.corners import A_DEFAULT, W_DEFAULT, Edge, corner, edges
from somass.vision.histogram import Window, histogram
from somass.vision.threshold import select
from somass.vision.trace import Binary, binarise, find_boundaries


@dataclass(frozen=True, eq=False)
class Outline:
    """One object the pipeline found: its boundary list and what §8.4–8.5 compute from it."""

    boundary: np.ndarray        #: N×2 int (x, y), closed, 8-connected, object on the right
    attributes: Attributes
    corner_index: np.ndarray    #: indices of the corners in ``boundary``
    edges: tuple[Edge, ...]     #: corner-to-corner edges, in boundary order

    @property
    def corners(self) -> np.ndarray:
        """K×2 (x, y) corner points."""
        return self.boundary[self.corner_index]

    @property
    def area(self) -> float:
        return self.attributes.area

    @property
    def centroid(self) -> tuple[float, float]:
        return self.attributes.centroid

    def as_dict(self) -> dict:
        d = self.attributes.as_dict()
        d["corners"] = [[int(x), int(y)] for x, y in self.corners]
        d["edges"] = [e.as_dict() for e in self.edges]
        return d


@dataclass(frozen=True, eq=False)
class Scene:
    """What the pipeline saw in one frame or window."""

    threshold: int                       #: object pixels are > threshold
    objects: tuple[Outline, ...]         #: largest area first
    size: tuple[int, int]                #: (width, height) of the frame
    window: Window | None = None
    method: str = "thesis"

    def as_dict(self) -> dict:
        return {
            "size": list(self.size),
            "window": list(self.window) if self.window is not None else None,
            "method": self.method,
            "threshold": int(self.threshold),
            "objects": [o.as_dict() for o in self.objects],
        }


def grey(image: np.ndarray) -> np.ndarray:
    """An 8-bit grey image from a grey or BGR(A) one."""
    if image.ndim == 3:
        code = cv2.COLOR_BGRA2GRAY if image.shape[2] == 4 else cv2.COLOR_BGR2GRAY
        image = cv2.cvtColor(image, code)
    if image.dtype != np.uint8:
        raise ValueError(f"the visual routines take 8-bit images, not {image.dtype}")
    return image


def outline(boundary: np.ndarray, w: int = W_DEFAULT, a: float = A_DEFAULT,
            t: float = math.inf, e: float = math.inf) -> Outline:
    """Attributes (§8.4), corners and edges (§8.5) of one traced boundary."""
    idx = corner(boundary, w, a, t, e)
    return Outline(boundary, attributes(boundary), idx, tuple(edges(boundary, idx)))


def closed(binary: Binary, size: int) -> Binary:
    """*binary* after a size×size morphological closing, its one-pixel border kept background."""
    m = cv2.morphologyEx(binary.mask, cv2.MORPH_CLOSE, np.ones((size, size), np.uint8),
                         borderType=cv2.BORDER_CONSTANT, borderValue=0)
    m[0, :] = m[-1, :] = 0
    m[:, 0] = m[:, -1] = 0
    return Binary(m, binary.origin)


def analyse(image: np.ndarray, window: Window | None = None, threshold: int | None = None,
            method: str = "thesis", step: int = 2, k: int = 3, w: int = W_DEFAULT,
            a: float = A_DEFAULT, t: float = math.inf, e: float = math.inf,
            min_area: float = 0.0, max_objects: int | None = None, close: int = 0) -> Scene:
    """Run the chapter-8 pipeline on a frame or a window of it.

    Args:
        image: 8-bit grey or BGR frame (x right, y down).
        window: (x, y, w, h) to look inside; coordinates stay the full frame's.
        threshold: a known threshold (skips the histogram, as in tracking, §8.7).
        method: ``thesis`` (§8.2.3), ``otsu`` or ``kittler`` when *threshold* is None.
        step: histogram subsampling (§8.7).
        k: the start scan rejects objects not wider than k pixels (§8.3).
        w, a, t, e: the corner filter's parameters (§8.5; thesis w=10, a=7, sharp only).
        min_area: drop objects with a smaller shoelace area (pixels²).
        max_objects: stop the scan after this many objects.
        close: if > 1, a morphological closing of that size on the binary image
            before the scan.  Not the thesis's: for wood whose dark grain falls
            below the threshold and would notch the outline (the simulated
            cell's parts).  0, the default, is the thesis's pipeline.

    Returns:
        a :class:`Scene`, objects largest first.
    """
    g = grey(image)
    if threshold is None:
        threshold = select(histogram(g, step=step, window=window), method)
        used = method
    else:
        used = "given"
    binary = binarise(g, threshold, window)
    if close > 1:
        binary = closed(binary, close)
    found = []
    for b in find_boundaries(binary, k=k, max_objects=max_objects):
        o = outline(b, w, a, t, e)
        if o.area >= min_area:
            found.append(o)
    found.sort(key=lambda o: -o.area)
    return Scene(threshold=int(threshold), objects=tuple(found), size=(g.shape[1], g.shape[0]),
                 window=tuple(int(v) for v in window) if window is not None else None, method=used)
