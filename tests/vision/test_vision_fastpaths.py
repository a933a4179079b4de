"""The fast paths of the visual routines give the plain paths' answers, to the bit (§8.2–8.5, §8.7).

The speed work of §8.7 replaced numpy plumbing with OpenCV calls and integer
arithmetic where the result is provably the same; these tables hold it to that.
"""
import math

import numpy as np
import pytest

from somass.vision import synth
from somass.vision.attributes import attributes
from somass.vision.corners import corner, curvature
from somass.vision.histogram import smooth
from somass.vision.threshold import valley
from somass.vision.trace import binarise, find_boundaries


def frame(seed, size=(120, 90)):
    rng = np.random.default_rng(seed)
    polys = [synth.ell(60, 45, 10, 17 * seed), synth.square(25, 20, 14, 5 * seed)]
    return synth.draw(rng, polys, size, synth.Look(grain=10, noise=3, shadow=12))


@pytest.mark.parametrize("T", [62, 62.5, 0, -0.0, -0.5, -1.0, -3, 254.5, 255, 256, 1e10, -1e10,
                               math.inf, -math.inf, math.nan, np.int64(100), np.float32(99.5)])
@pytest.mark.parametrize("window", [None, (20, 10, 70, 60), (-5, -5, 40, 300)])
def test_binarise_is_greater_than_threshold(T, window):
    """binarise by cv2.threshold is exactly ``image > T`` (§8.2.1), padded by one background pixel."""
    img = np.random.default_rng(3).integers(0, 256, (90, 120)).astype(np.uint8)
    b = binarise(img, T, window)
    x0, y0 = b.origin
    w, h = b.size
    ref = np.zeros((h + 2, w + 2), np.uint8)
    ref[1:-1, 1:-1] = img[y0:y0 + h, x0:x0 + w] > T
    assert np.array_equal(b.mask, ref)


@pytest.mark.parametrize("seed", range(6))
def test_integer_attributes_equal_the_float_path_bit_for_bit(seed):
    """cv2.moments on the tracer's int32 list recovers the exact shoelace and Green's sums (§8.4)."""
    img = frame(seed)
    bs = find_boundaries(binarise(img, valley(np.bincount(img.ravel(), minlength=256)).threshold), k=3)
    assert bs
    for b in bs:
        fast, plain = attributes(b), attributes(b.astype(np.float64))
        assert b.dtype == np.int32
        assert fast == plain
        reversed_list = attributes(np.ascontiguousarray(b[::-1]))   # the other winding: same numbers
        assert reversed_list.area == fast.area and reversed_list.centroid == fast.centroid


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("w, a", [(10, 7.0), (5, 3.0), (3, 2.0)])
def test_integer_curvature_and_corners_equal_the_float_path(seed, w, a):
    """The worm's D (8.21) on integer points is exact, so the int and float paths agree to the bit (§8.5)."""
    img = frame(seed)
    for b in find_boundaries(binarise(img, 80), k=3):
        assert np.array_equal(curvature(b, w), curvature(b.astype(np.float64), w))
        assert np.array_equal(corner(b, w, a), corner(b.astype(np.float64), w, a))


def sharp_reference(D, a):
    """Figure 8-7 read literally: walk the cyclic list from a point at or below a, and report the
    first largest D of each run above a."""
    n = len(D)
    if all(d > a for d in D):
        return [int(np.argmax(D))]
    s = next(i for i in range(n) if D[i] <= a)
    out, best = [], None
    for j in range(1, n + 1):
        i = (s + j) % n
        if D[i] > a:
            if best is None or D[i] > D[best]:
                best = i
        elif best is not None:
            out.append(best)
            best = None
    return sorted(out)


@pytest.mark.parametrize("seed", range(8))
def test_sharp_runs_match_a_literal_walk(seed):
    """The vectorised run finder reports the same peaks as the literal walk, before merging close ones."""
    rng = np.random.default_rng(seed)
    D = np.round(rng.uniform(0, 12, 60 + 10 * seed), 1)
    ref = sharp_reference(D.tolist(), 7.0)
    ours = corner_peaks(D, 7.0)
    assert ours == ref


def corner_peaks(D, a):
    from somass.vision.corners import _sharp
    return _sharp(D, a, 1).tolist()          # w = 1: merging gap 1 only joins neighbours


@pytest.mark.parametrize("passes", [1, 2, 5, 8, 13])
def test_smooth_by_correlation_equals_one_binomial_convolution(passes):
    """smooth is one convolution with the binomial mask of *passes* ¼[1,2,1] passes, ends extended (§8.2.3)."""
    h = np.random.default_rng(passes).integers(0, 500, 256).astype(np.float32)
    k = np.array([1.0])
    for _ in range(passes):
        k = np.convolve(k, [0.25, 0.5, 0.25])
    ext = np.concatenate((np.full(passes, h[0]), h, np.full(passes, h[-1]))).astype(np.float64)
    assert np.array_equal(smooth(h, passes), np.convolve(ext, k, mode="valid"))


def blob_mask(seed, size=(70, 60)):
    """Random blobs with holes and one-pixel necks: every kind of turn the observer makes."""
    rng = np.random.default_rng(seed)
    img = (rng.random(size[::-1]) < 0.45).astype(np.uint8) * 200
    return binarise(img, 100)


@pytest.mark.parametrize("seed", range(5))
def test_unreduced_heading_tracer_equals_the_mod_4_tracer(seed):
    """The tracer with the heading kept unreduced reports the same points and turn count (§8.3)."""
    import somass.vision.trace as tr
    b = blob_mask(seed)
    img, Wp = b.mask.tobytes(), b.width
    starts = tr.start_candidates(b, 0)[:40].tolist()
    assert starts
    for c in starts:
        if not img[c - 1]:
            assert tr._trace_turns(img, Wp, c, 10 ** 6) == tr._trace_turns_mod(img, Wp, c, 10 ** 6)


def test_a_boundary_winding_past_the_tables_falls_back(monkeypatch):
    """With tables one heading-cycle long, any outline turning left twice in a row runs off them;
    the reference tracer then gives the same boundaries."""
    import somass.vision.trace as tr
    b = binarise(frame(2), 80)
    want = [x.tolist() for x in find_boundaries(b, 3)]
    calls = []
    real = tr._trace_turns_mod
    monkeypatch.setattr(tr, "_WRAP", 1)
    monkeypatch.setattr(tr, "_trace_turns_mod", lambda *a: calls.append(1) or real(*a))
    tr._heading_tables.cache_clear()
    try:
        got = [x.tolist() for x in find_boundaries(b, 3)]
    finally:
        tr._heading_tables.cache_clear()
    assert calls and got == want
