"""Fingertip blobs in small windows, and tracking them (thesis §4.6, §8.7, appendix A).

"The fingertips are painted white, so they are the brightest objects in the
scene" (§4.6).  ``find-fingertips`` makes two windows, one per fingertip,
finds "blobs with properties of white fingertips" and returns "the centroid
of the two lowest blobs"; ``camera-track-tips`` makes small windows centred
on each fingertip, finds the blobs again and keeps "the most similar to the
previous blobs" (appendix A).  In tracking, the threshold is found once at
the start and reused (§8.7), so :func:`track_tip` takes it as an argument.
"""
from __future__ import annotations

import numpy as np

from somass.vision.blobs import Blob, blobs_of, clip_window
from somass.vision.histogram import Window, crop


def tip_threshold(grey: np.ndarray, window: Window | None = None) -> int:
    """A threshold for white fingertips in a window: halfway from its median to its brightest level.

    The brightest level is the 99.5th percentile, so a few hot pixels do not set it.
    """
    v = crop(grey, window)
    lo, hi = np.percentile(v, (50, 99.5))
    return int(round(0.5 * (float(lo) + float(hi))))


def _bright_blobs(grey: np.ndarray, threshold: float, window: Window, min_area: int,
                  max_area: int | None = None) -> list[Blob]:
    """``find_blobs(grey > threshold, grey, window, ...)``, comparing only the window's pixels (a tracking
    window is a few hundred pixels of a full frame)."""
    got = clip_window(window, grey.shape)
    if got is None:
        return []
    x0, y0, x1, y1 = got
    sub = grey[y0:y1, x0:x1]
    return blobs_of((sub > threshold).astype(np.uint8), sub, (x0, y0), min_area, max_area)


def find_tip(grey: np.ndarray, window: Window, threshold: int | None = None, min_area: int = 4,
             max_area: int | None = None, min_level: int = 90) -> Blob | None:
    """The fingertip in *window*: the lowest of the brightest qualifying blobs (appendix A), or None.

    Args:
        grey: 8-bit grey frame.
        window: (x, y, w, h) around one fingertip.
        threshold: grey level above which a pixel may be fingertip (default :func:`tip_threshold`).
        min_area, max_area: a fingertip's size in pixels.
        min_level: a fingertip's mean grey level must reach this (white paint, even on its shaded side).
    """
    t = tip_threshold(grey, window) if threshold is None else threshold
    blobs = [b for b in _bright_blobs(grey, t, window, min_area, max_area) if b.mean >= min_level]
    if not blobs:
        return None
    top = max(b.mean for b in blobs)
    bright = [b for b in blobs if b.mean >= top - 0.1 * (top - t)]
    return max(bright, key=lambda b: b.centroid[1])


def find_fingertips(grey: np.ndarray, windows: tuple[Window, Window], threshold: int | None = None,
                    **props) -> tuple[Blob, Blob] | None:
    """Both fingertips, one per window (``find-fingertips``, appendix A), or None if either is missing."""
    tips = tuple(find_tip(grey, w, threshold, **props) for w in windows)
    if any(t is None for t in tips):
        return None
    return tips  # type: ignore[return-value]


def window_around(point: tuple[float, float], size: tuple[int, int], frame: tuple[int, int]) -> Window:
    """A (x, y, w, h) window of *size* (w, h) centred on *point*, kept inside a *frame* of (width, height)."""
    w, h = size
    x = int(round(point[0] - w / 2))
    y = int(round(point[1] - h / 2))
    x = min(max(x, 0), max(frame[0] - w, 0))
    y = min(max(y, 0), max(frame[1] - h, 0))
    return (x, y, min(w, frame[0]), min(h, frame[1]))


def track_tip(grey: np.ndarray, previous: Blob, threshold: int, size: tuple[int, int] = (40, 40),
              min_similarity: float = 0.3, min_area: int = 4) -> Blob | None:
    """Follow one fingertip: in a window centred on its last centroid, the blob most like it (appendix A).

    Similarity is :meth:`Blob.similarity` discounted by the distance moved
    (relative to the window), so of two alike blobs the nearer wins.  Returns
    None — track lost — when nothing is similar enough.
    """
    win = window_around(previous.centroid, size, (grey.shape[1], grey.shape[0]))
    blobs = _bright_blobs(grey, threshold, win, min_area)
    best, score = None, min_similarity
    half = 0.5 * float(np.hypot(*size))
    for b in blobs:
        d = float(np.hypot(b.centroid[0] - previous.centroid[0], b.centroid[1] - previous.centroid[1]))
        s = previous.similarity(b) * max(0.0, 1.0 - d / half)
        if s > score:
            best, score = b, s
    return best


def track_fingertips(grey: np.ndarray, previous: tuple[Blob, Blob], threshold: int,
                     size: tuple[int, int] = (40, 40), min_similarity: float = 0.3) -> tuple[Blob, Blob] | None:
    """Both fingertips tracked (``camera-track-tips``); None if either is lost."""
    tips = tuple(track_tip(grey, p, threshold, size, min_similarity) for p in previous)
    if any(t is None for t in tips):
        return None
    return tips  # type: ignore[return-value]
