"""The shape attractor (§8.6) recovers a known motion between noisy segment sets."""
import math

import numpy as np
import pytest

from somass.vision import synth
from somass.vision.attractor import Alignment, attract, closeness, segments


def outline(pts):
    pts = np.asarray(pts, float)
    return np.concatenate([pts, np.roll(pts, -1, axis=0)], axis=1)


TARGET = np.concatenate([outline(synth.ell(110, 120, 30, 0)), outline(synth.square(200, 110, 40, 0))])


def moved(segs, angle_deg, shift, scale=1.0, centre=(150, 120)):
    a = math.radians(angle_deg)
    R = scale * np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    c = np.asarray(centre, float)
    f = lambda p: (p - c) @ R.T + c + np.asarray(shift, float)
    return np.concatenate([f(segs[:, :2]), f(segs[:, 2:])], axis=1)


@pytest.mark.parametrize("angle,shift,noise,drop,extra", [
    (0, (12, -7), 0.0, 0, 0),
    (10, (0, 0), 0.0, 0, 0),
    (-14, (18, 9), 0.0, 0, 0),
    (8, (-10, 15), 1.0, 0, 0),
    (-12, (15, -9), 1.0, 1, 1),
    (15, (-20, -5), 0.7, 2, 2),
])
def test_recovers_translation_and_rotation(angle, shift, noise, drop, extra):
    rng = np.random.default_rng(abs(angle) + drop)
    mobile = moved(TARGET, angle, shift) + rng.normal(0, noise, TARGET.shape)
    if drop:
        mobile = np.delete(mobile, rng.choice(len(mobile), drop, replace=False), axis=0)
    if extra:
        starts = rng.uniform(60, 240, (extra, 2))
        mobile = np.vstack([mobile, np.hstack([starts, starts + rng.uniform(-25, 25, (extra, 2))])])
    al = attract(mobile, TARGET)
    assert abs(al.angle_deg + angle) < (0.2 if noise == 0 else 2.0)
    # the mobile vertices land on the true ones
    truth = moved(TARGET, angle, shift)
    err = np.abs(al.apply(truth[:, :2]) - TARGET[:, :2]).max()
    assert err < (0.3 if noise == 0 else 3.0)
    assert al.scale == pytest.approx(1.0) and al.rho > 0.9


def test_dilation():
    mobile = moved(TARGET, 6, (8, -4), scale=0.9)
    al = attract(mobile, TARGET, dilate=True, iterations=80)
    assert al.scale == pytest.approx(1 / 0.9, rel=0.01)
    assert abs(al.angle_deg + 6) < 0.5


def test_first_iteration_only_aligns_centroids():
    """With r ≈ 0 every weight is the sum of the two lengths (§8.6.2)."""
    mobile = moved(TARGET, 10, (30, 0))
    w, v, theta = closeness(segments(mobile), segments(TARGET), rho=0.0)
    lp = np.hypot(mobile[:, 2] - mobile[:, 0], mobile[:, 3] - mobile[:, 1])[:, None]
    lq = np.hypot(TARGET[:, 2] - TARGET[:, 0], TARGET[:, 3] - TARGET[:, 1])[None, :]
    np.testing.assert_allclose(w, lp + lq)
    one = attract(mobile, TARGET, iterations=1, rho0=1e-6)
    assert abs(one.angle_deg) < 0.05


def test_divergence_formula_matches_the_integral():
    p = np.array([[0.0, 0.0, 10.0, 2.0]])
    q = np.array([[3.0, 4.0, 9.0, 11.0]])
    t = np.linspace(0, 1, 20001)
    pt = p[0, :2] + t[:, None] * (p[0, 2:] - p[0, :2])
    qt = q[0, :2] + t[:, None] * (q[0, 2:] - q[0, :2])
    integral = np.trapezoid(((pt - qt) ** 2).sum(1), t)
    K = 0.01
    w, _, _ = closeness(p, q, rho=1.0, C=0.0, K=K)
    lens = np.hypot(*(p[0, 2:] - p[0, :2])) + np.hypot(*(q[0, 2:] - q[0, :2]))
    # a lone pair: w is exp(−Kδ²)·lengths rescaled by its own maximum, so it equals the lengths
    assert w[0, 0] == pytest.approx(lens)
    r, s = p[0, :2] - q[0, :2], (p[0, 2:] - p[0, :2]) - (q[0, 2:] - q[0, :2])
    assert r @ r + s @ s / 3 + r @ s == pytest.approx(integral, rel=1e-6)


def test_alignment_matrix_and_displacement():
    al = Alignment(angle_deg=90, scale=1, translation=(10, 0), iterations=1, rho=1)
    np.testing.assert_allclose(al.apply(np.array([[1.0, 0.0]])), [[10, 1]], atol=1e-12)
    assert al.displacement((1.0, 0.0)) == pytest.approx((9.0, 1.0))


def test_needs_segments():
    with pytest.raises(ValueError):
        attract(np.zeros((0, 4)), TARGET)
