"""Histogram, smoothing and thresholds (§8.2) against OpenCV and known mixtures."""
import math

import cv2
import numpy as np
import pytest

from somass.vision import synth
from somass.vision.histogram import histogram, smooth, smooth_passes
from somass.vision.threshold import kittler_illingworth, otsu, select, thesis_threshold, valley


def bimodal(seed, m1, s1, m2, s2, frac, size=(128, 128)):
    rng = np.random.default_rng(seed)
    n = size[0] * size[1]
    k = int(frac * n)
    v = np.concatenate([rng.normal(m1, s1, n - k), rng.normal(m2, s2, k)])
    rng.shuffle(v)
    return np.clip(np.round(v), 0, 255).astype(np.uint8).reshape(size)


@pytest.mark.parametrize("step", [1, 2, 3, 4])
def test_histogram_subsamples_like_bincount(step):
    img = bimodal(1, 40, 8, 160, 20, 0.3)
    h = histogram(img, step=step)
    assert h.shape == (256,)
    np.testing.assert_array_equal(h, np.bincount(img[::step, ::step].ravel(), minlength=256))


def test_histogram_window_counts_only_the_window():
    img = np.zeros((50, 60), np.uint8)
    img[10:20, 30:40] = 200
    h = histogram(img, window=(30, 10, 10, 10))
    assert h[200] == 100 and h.sum() == 100


@pytest.mark.parametrize("passes", [1, 3, 8, 12])
def test_smooth_is_repeated_121_passes(passes):
    h = np.random.default_rng(passes).integers(0, 500, 256).astype(float)
    a, b = smooth(h, passes), smooth_passes(h, passes)
    np.testing.assert_allclose(a[passes:-passes], b[passes:-passes], rtol=1e-12)
    assert abs(a.sum() - h.sum()) / h.sum() < 0.02
    # smoothing lowers the noise: the result is smoother than the input
    assert np.abs(np.diff(a)).sum() < np.abs(np.diff(h)).sum() / 2


@pytest.mark.parametrize("seed,m1,s1,m2,s2,frac", [
    (1, 40, 8, 160, 20, 0.3), (2, 30, 4, 140, 25, 0.1), (3, 80, 15, 200, 10, 0.5),
    (4, 20, 5, 100, 30, 0.25), (5, 60, 10, 120, 10, 0.4),
])
def test_otsu_matches_opencv(seed, m1, s1, m2, s2, frac):
    img = bimodal(seed, m1, s1, m2, s2, frac)
    t_cv, _ = cv2.threshold(img, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    assert abs(otsu(histogram(img)) - int(t_cv)) <= 1


@pytest.mark.parametrize("seed,m1,s1,m2,s2,frac", [
    (1, 40, 8, 160, 20, 0.3), (2, 30, 4, 140, 25, 0.1), (4, 20, 5, 100, 30, 0.25),
])
def test_kittler_illingworth_finds_the_minimum_error_split(seed, m1, s1, m2, s2, frac):
    img = bimodal(seed, m1, s1, m2, s2, frac)
    t = kittler_illingworth(histogram(img))
    # the Bayes boundary of the two Gaussians, solved numerically
    z = np.arange(256) + 0.5
    d1 = (1 - frac) / s1 * np.exp(-0.5 * ((z - m1) / s1) ** 2)
    d2 = frac / s2 * np.exp(-0.5 * ((z - m2) / s2) ** 2)
    between = (z > m1) & (z < m2)
    bayes = int(np.argmin(np.where(between, np.abs(d1 - d2), np.inf)))

    def error(th):  # the probability of misclassifying a pixel with threshold th
        c = th + 0.5
        return (1 - frac) * 0.5 * math.erfc((c - m1) / (s1 * math.sqrt(2))) + \
            frac * 0.5 * math.erfc((m2 - c) / (s2 * math.sqrt(2)))

    assert m1 < t < m2
    assert error(t) <= error(bayes) + 0.002


LOOKS = {
    "plain": synth.Look(),
    "grain": synth.Look(grain=25),
    "shadow": synth.Look(shadow=14),
    "shadow+grain+noise": synth.Look(shadow=14, grain=20, noise=5),
    "dim wood": synth.Look(wood=(90, 20)),
}


@pytest.mark.parametrize("look", list(LOOKS))
@pytest.mark.parametrize("seed", [0, 1])
def test_thesis_threshold_separates_cloth_from_wood(look, seed):
    rng = np.random.default_rng(seed)
    polys = [synth.square(90, 100, 60, 20), synth.ell(180, 150, 25, -30)]
    lk = LOOKS[look]
    img = synth.draw(rng, polys, look=lk)
    truth = np.zeros(img.shape, np.uint8)
    for p in polys:
        cv2.fillPoly(truth, [np.round(p).astype(np.int32)], 1)
    T = thesis_threshold(histogram(img, step=2))
    v = valley(histogram(img, step=2))
    assert abs(v.peak - lk.cloth[0]) <= 3                  # the peak found is the cloth's
    assert T > lk.cloth[0] + 2 * lk.cloth[1]
    wrong = np.count_nonzero((img > T) != (truth > 0)) / truth.size
    assert wrong < 0.003


def test_thesis_threshold_ignores_a_big_shadow_mode():
    """Trimodal histogram (figure 8-4): a large shadow darker than the cloth must not move the threshold."""
    rng = np.random.default_rng(7)
    img = rng.normal(45, 4, (128, 128))                    # cloth
    img[:, :45] = rng.normal(29, 4, (128, 45))             # a shadow over a third of the view
    img[30:90, 60:110] = rng.normal(150, 18, (60, 50))     # the part
    img = np.clip(np.round(img), 0, 255).astype(np.uint8)
    h = histogram(img)
    s = smooth(h)
    assert s[29] > 0.4 * s.max()                           # the shadow really is a third, large mode
    T = thesis_threshold(h)
    assert 45 + 8 < T < 150 - 3 * 18
    assert np.count_nonzero(img > T) == pytest.approx(60 * 50, rel=0.01)


def test_methods_by_name():
    img = bimodal(1, 40, 8, 160, 20, 0.3)
    h = histogram(img)
    assert select(h, "otsu") == otsu(h) and select(h, "kittler") == kittler_illingworth(h)
    with pytest.raises(ValueError, match="unknown threshold method"):
        select(h, "magic")
