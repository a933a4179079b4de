"""Colour classification of the hand marker (thesis §4.5, appendix A ``find-hand-marker``).

"The behavioural module to locate the hand looks for a special mark on the
robot hand.  This mark is brightly coloured.  A simple spectrum
classification scheme based on intensity values of {Red, Green, Blue} is
used to separate the mark from the background and calculate its centroid"
(§4.5).  The pseudo-code switches the camera to its red channel, finds blobs
with the marker's properties and returns the centroid (appendix A).

A colour is named by which channels are *high* and which *low*: red is R high
with G and B low; yellow is R and G high with B low.  A pixel is marker when
its weakest high channel is at least ``level`` and exceeds its strongest low
channel by at least ``margin``.  On a black hand, a black cloth and grey wood
(all channels alike) only a saturated colour passes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from somass.vision.blobs import Blob, blobs_of, clip_window
from somass.vision.histogram import Window

_CH = {"b": 0, "g": 1, "r": 2}


@dataclass(frozen=True)
class MarkerColour:
    """A spectrum class: channels that must be high and channels that must be low (BGR frames)."""

    name: str
    high: tuple[int, ...]    #: BGR channel indices
    low: tuple[int, ...]
    level: int = 110         #: the weakest high channel must reach this
    margin: int = 60         #: … and beat the strongest low channel by this

    def classify(self, bgr: np.ndarray) -> np.ndarray:
        """uint8 0/1 mask of the pixels in this colour class."""
        if bgr.ndim != 3 or bgr.shape[2] < 3:
            raise ValueError("find-hand-marker needs a colour (BGR) picture")
        hi = bgr[..., self.high[0]]
        for c in self.high[1:]:
            hi = np.minimum(hi, bgr[..., c])
        lo = bgr[..., self.low[0]]
        for c in self.low[1:]:
            lo = np.maximum(lo, bgr[..., c])
        hi16 = hi.astype(np.int16)
        return ((hi16 >= self.level) & (hi16 - lo >= self.margin)).astype(np.uint8)

    def score(self, bgr: np.ndarray) -> np.ndarray:
        """Per-pixel margin of the weakest high channel over the strongest low one (for blob means)."""
        hi = bgr[..., list(self.high)].min(axis=-1).astype(np.int16)
        lo = bgr[..., list(self.low)].max(axis=-1).astype(np.int16)
        return np.clip(hi - lo, 0, 255).astype(np.uint8)


def colour(name: str, level: int = 110, margin: int = 60) -> MarkerColour:
    """A named colour class: red, green, blue, yellow, magenta or cyan."""
    table = {"red": "r", "green": "g", "blue": "b", "yellow": "rg", "magenta": "rb", "cyan": "gb"}
    if name not in table:
        raise ValueError(f"unknown marker colour {name!r}; choose one of {', '.join(table)}")
    high = tuple(_CH[c] for c in table[name])
    low = tuple(i for i in range(3) if i not in high)
    return MarkerColour(name, high, low, level, margin)


def find_hand_marker(bgr: np.ndarray, marker: MarkerColour | str = "red", min_area: int = 6,
                     max_area: int | None = None, window: Window | None = None) -> Blob | None:
    """The hand marker's blob — the largest blob of the marker colour (§4.5) — or None if not seen.

    Its ``centroid`` is the ``loc`` of the appendix-A pseudo-code; its ``mean``
    is the mean colour margin (how saturated the marker looks).
    """
    mc = colour(marker) if isinstance(marker, str) else marker
    x0, y0 = 0, 0
    if bgr.ndim != 3 or bgr.shape[2] < 3:
        raise ValueError("find-hand-marker needs a colour (BGR) picture")
    if window is not None:          # classified and scored inside the window only (each pixel on its own)
        got = clip_window(window, bgr.shape)
        if got is None:
            return None
        x0, y0, x1, y1 = got
        bgr = bgr[y0:y1, x0:x1]
    mask = mc.classify(bgr)
    blobs = blobs_of(mask, lambda ys, xs: mc.score(bgr[ys, xs]), (x0, y0), min_area, max_area)
    return blobs[0] if blobs else None
