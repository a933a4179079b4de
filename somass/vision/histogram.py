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

    *passes* applications of the mask are one binomial mask of width
    2·passes + 1 (standard deviation √(passes/2) bins), so it is applied as one
    convolution; the ends are extended with the end bins' values.  (The
    thesis's shift-and-add trick made each pass cheap in C; here one
    vectorised convolution is cheaper than *passes* of them.)
    """
    h = np.asarray(hist, dtype=np.float64)
    if passes <= 0:
        return h.copy()
    n = h.size
    ext = np.empty(n + 2 * passes)
    ext[:passes] = h[0]
    ext[passes:n + passes] = h
    ext[n + passes:] = h[-1]
    # The binomial mask is symmetric, so the correlation is the convolution (numpy's convolve is
    # this very call with the mask reversed), without the wrapper's overhead.
    return np.correlate(ext, _binomial(passes), mode="valid")


def smooth_passes(hist: np.ndarray, passes: int = 8) -> np.ndarray:
    """The same smoothing done literally, one ¼·[1, 2, 1] pass at a time (the reference for :func:`smooth`)."""
    h = np.asarray(hist, dtype=np.float64)
    for _ in range(max(passes, 0)):
        p = np.concatenate(([h[0]], h, [h[-1]]))
        h = 0.25 * p[:-2] + 0.5 * p[1:-1] + 0.25 * p[2:]
    return h


_BINOMIAL: dict[int, np.ndarray] = {}


def _binomial(passes: int) -> np.ndarray:
    k = _BINOMIAL.get(passes)
    if k is None:
        k = np.array([1.0])
        for _ in range(passes):
            k = np.convolve(k, _MASK.astype(np.float64))
        _BINOMIAL[passes] = k
    return k
