"""Global threshold selection from a grey-level histogram (thesis §8.2, §4.6).

The thesis's own method (§8.2.3, §4.6, figure 4-13): the histogram of a Soma
scene is the sum of three distributions — the black cloth (the highest peak,
small variance), the wooden part (a low, wide mode, brighter), and the shadow
(darker than the cloth).  The background peak is the most invariant feature,
so the method finds it and searches for the valley to its *right*, after
smoothing away the noise that would otherwise stop the search at a false
local minimum.  The shadow lies to the left of the peak and is never crossed.

Otsu (1979) and Kittler & Illingworth (1985), the two classic global methods
the thesis cites from Lee, Chung and Park's comparison (§8.2), are offered on
the same histogram for comparison.

Every threshold ``T`` follows the rule of §8.2.1: a pixel belongs to an object
when its intensity is **greater than** ``T``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from somass.vision.histogram import smooth


@dataclass(frozen=True)
class Valley:
    """What the thesis's threshold search found (§8.2.3), for display and tests."""

    threshold: int   #: object pixels are > threshold
    peak: int        #: the background (cloth) peak's grey level
    spread: float    #: the background distribution's standard deviation, from its right half-width
    tail: int        #: where the smoothed background distribution has fallen to the floor (or the valley)


def valley(hist: np.ndarray, passes: int = 8, depth: float = 0.5, floor: float = 1e-3,
           max_gap: float = 2.0) -> Valley:
    """The thesis's threshold: the valley to the right of the background peak (§8.2.3, §4.6).

    Args:
        hist: 256 counts (see :func:`somass.vision.histogram.histogram`).
        passes: ¼·[1, 2, 1] smoothing passes before the search.
        depth: a local minimum counts as the valley only once the smoothed
            histogram has fallen below ``depth`` × the peak (a dip on the peak's
            shoulder is noise, not a valley).
        floor: below ``floor`` × the peak the background distribution has ended.
        max_gap: where the valley is a flat empty stretch (a well separated
            object), the threshold goes to its middle, but no further than
            ``max_gap`` background standard deviations beyond where it ended,
            so a dim object beyond a wide gap is still kept.

    Returns:
        a :class:`Valley`; ``valley(...).threshold`` is the threshold.
    """
    # The search is a short walk to the right of the peak: plain Python on that part of the
    # smoothed histogram beats a dozen numpy calls on 256 numbers.
    sa = smooth(hist, passes)
    n = sa.size
    peak = int(sa.argmax())
    top = float(sa[peak])
    if top <= 0:
        raise ValueError("empty histogram")
    right = sa[peak:].tolist()
    m = len(right)
    # The spread of the background from its right half-width (the shadow is on the left).
    hh = 0.5 * top
    half = m - 1
    for j, v in enumerate(right):
        if v < hh:
            half = j
            break
    spread = max(half / 1.1774, 0.5)
    lo = floor * top
    dt = depth * top
    # Walk right from the peak to the first deep local minimum or to the floor.
    j = -1
    for i in range(m):
        v = right[i]
        if v <= lo or (i + 1 < m and right[i + 1] > v and v < dt):
            j = i
            break
    if j < 0:
        t = n - 2 - peak
        return Valley(threshold=peak + max(t, 0), peak=peak, spread=spread, tail=n - 1)
    tail = peak + j
    t = tail
    if right[j] <= lo:
        # A flat, empty valley: go to its middle, bounded by max_gap·spread.
        end = n - 1
        for i in range(j, m):
            if right[i] > lo:
                end = peak + i
                break
        t = min((tail + end) // 2, tail + int(round(max_gap * spread)))
    return Valley(threshold=int(min(t, n - 2)), peak=peak, spread=float(spread), tail=int(tail))


def thesis_threshold(hist: np.ndarray, passes: int = 8) -> int:
    """The thesis's threshold (§8.2.3) as a number: object pixels are greater than it."""
    return valley(hist, passes).threshold


def _normalised(hist: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The histogram as probabilities, and the grey levels they belong to."""
    p = np.asarray(hist, dtype=np.float64)
    total = p.sum()
    if total <= 0:
        raise ValueError("empty histogram")
    return p / total, np.arange(p.size, dtype=np.float64)


def otsu(hist: np.ndarray) -> int:
    """Otsu's (1979) threshold: the split maximising the between-class variance (§8.2).

    Classes are ``[0, T]`` and ``[T+1, 255]``, as in ``cv2.threshold(..., THRESH_OTSU)``.
    """
    p, g = _normalised(hist)
    w = np.cumsum(p)
    mu = np.cumsum(p * g)
    mt = mu[-1]
    denom = w * (1.0 - w)
    with np.errstate(divide="ignore", invalid="ignore"):
        sb = np.where(denom > 1e-12, (mt * w - mu) ** 2 / denom, 0.0)
    return int(np.argmax(sb[:-1]))


def kittler_illingworth(hist: np.ndarray) -> int:
    """Kittler and Illingworth's (1985) minimum-error threshold (§8.2, equation 8.7).

    Fits a Gaussian to each side of every candidate split and keeps the split
    minimising J(T) = 1 + 2[P₁ ln σ₁ + P₂ ln σ₂] − 2[P₁ ln P₁ + P₂ ln P₂]; it
    is the Gaussian solution of P₁p₁(T) = P₂p₂(T).
    """
    p, g = _normalised(hist)
    P1 = np.cumsum(p)
    M1 = np.cumsum(p * g)
    S1 = np.cumsum(p * g * g)
    P2 = 1.0 - P1
    M2 = M1[-1] - M1
    S2 = S1[-1] - S1
    eps = 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        m1, m2 = M1 / np.maximum(P1, eps), M2 / np.maximum(P2, eps)
        v1 = S1 / np.maximum(P1, eps) - m1 * m1
        v2 = S2 / np.maximum(P2, eps) - m2 * m2
        ok = (P1 > eps) & (P2 > eps) & (v1 > eps) & (v2 > eps)
        J = 1 + 2 * (P1 * np.log(np.sqrt(np.abs(v1)) + eps) + P2 * np.log(np.sqrt(np.abs(v2)) + eps)) \
            - 2 * (P1 * np.log(P1 + eps) + P2 * np.log(P2 + eps))
    J = np.where(ok, J, np.inf)
    J[-1] = np.inf
    if not np.isfinite(J).any():
        return otsu(hist)
    return int(np.argmin(J))


#: The methods ``somass vision --method`` and :func:`select` know, by name.
METHODS = {"thesis": thesis_threshold, "otsu": otsu, "kittler": kittler_illingworth}


def select(hist: np.ndarray, method: str = "thesis") -> int:
    """The threshold by the named method (``thesis``, ``otsu`` or ``kittler``)."""
    try:
        return METHODS[method](hist)
    except KeyError:
        raise ValueError(f"unknown threshold method {method!r}; choose one of {', '.join(METHODS)}") from None
