"""Grey-level histograms and their smoothing (thesis §8.2.3, §8.7).

The thesis computed the histogram from a *subsampled* image, because moving
pixels was the bottle-neck (§8.7: "we reduced the time to transfer data by
using subsampling to compute a histogram"), and smoothed it by repeated
averaging with the 1×3 mask ¼·[1, 2, 1] (§8.2.3): the Gaussian mask with the
smallest central weight whose coefficients are powers of two, so smoothing is
shifts and adds only.
"""
from __future__ import annotations

import cv2
import numpy as np

Window = tuple[int, int, int, int]  #: (x, y, w, h) in pixels, x right, y down

_MASK = np.array([0.25, 0.5, 0.25], dtype=np.float32)


def crop(image: np.ndarray, window: Window | None) -> np.ndarray:
    """The view of *image* inside *window* (x, y, w, h), clipped to the frame.

    Raises:
        ValueError: if the window does not overlap the image.
    """
    if window is None:
        return image
    x, y, w, h = (int(v) for v in window)
    H, W = image.shape[:2]
    x0, y0 = max(x, 0), max(y, 0)
    x1, y1 = min(x + w, W), min(y + h, H)
    if x1 <= x0 or y1 <= y0:
        raise ValueError(f"window {tuple(window)} does not overlap the {W}x{H} image")
    return image[y0:y1, x0:x1]


def histogram(image: np.ndarray, step: int = 1, window: Window | None = None) -> np.ndarray:
    """The 256-bin histogram of an 8-bit grey image, sampling every *step*-th row and column (§8.7).

    Args:
        image: ``uint8`` H×W grey image.
        step: subsampling interval; 2 reads a quarter of the pixels.
        window: optional (x, y, w, h) region of interest.

    Returns:
        ``float32`` array of 256 counts.
    """
    if image.dtype != np.uint8 or image.ndim != 2:
        raise ValueError(f"histogram needs an 8-bit grey image, not {image.dtype} with shape {image.shape}")
    if step < 1:
        raise ValueError(f"subsampling step must be ≥ 1, not {step}")
    view = crop(image, window)
    if step > 1:
        view = view[::step, ::step]
    # calcHist is the histogram primitive; it reads a strided view without copying.
    return cv2.calcHist([np.ascontiguousarray(view)], [0], None, [256], [0, 256]).ravel()


def smooth(hist: np.ndarray, passes: int = 8) -> np.ndarray:
    """Gaussian smoothing of a histogram by *passes* repeated ¼·[1, 2, 1] averages (§8.2.3).

    *passes* applications of the mask equal one binomial mask of width
    2·passes + 1 (standard deviation √(passes/2) bins).  The ends are
    replicated, so the total count is preserved except at the extreme bins.
    """
    h = np.asarray(hist, dtype=np.float32)
    if passes <= 0:
        return h.copy()
    for _ in range(passes):
        p = np.empty(h.size + 2, dtype=np.float32)
        p[1:-1] = h
        p[0], p[-1] = h[0], h[-1]
        h = 0.25 * p[:-2] + 0.5 * p[1:-1] + 0.25 * p[2:]
    return h
