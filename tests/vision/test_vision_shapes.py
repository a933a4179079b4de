"""Attributes (§8.4), corners and edges (§8.5) on drawn shapes with known geometry, and against OpenCV."""
import math

import cv2
import numpy as np
import pytest

from somass.vision import synth
from somass.vision.attributes import attributes
from somass.vision.corners import corner, curvature, edges
from somass.vision.pipeline import analyse
from somass.vision.trace import binarise, find_boundaries

LOOKS = {
    "clean": synth.Look(),
    "noise": synth.Look(noise=6),
    "wood grain": synth.Look(grain=25),
    "shadow": synth.Look(shadow=14),
    "all": synth.Look(noise=5, grain=20, shadow=14),
}


def match(found, truth, tol):
    """Every true vertex has a found corner within tol, and no extra corners."""
    found = np.asarray(found, float)
    if len(found) != len(truth):
        return False, f"{len(found)} corners for {len(truth)} vertices"
    d = [float(np.min(np.hypot(*(found - v).T))) for v in truth]
    return max(d) <= tol, f"worst vertex {max(d):.2f} px"


@pytest.mark.parametrize("look", list(LOOKS))
@pytest.mark.parametrize("angle", [0, 13, 30, 45, 62, 81])
def test_rotated_square(look, angle):
    rng = np.random.default_rng(angle)
    p = synth.square(128, 128, 64, angle)
    scene = analyse(synth.draw(rng, [p], look=LOOKS[look]))
    assert len(scene.objects) == 1
    o = scene.objects[0]
    ok, why = match(o.corners, p, 3.0)
    assert ok, why
    assert o.area == pytest.approx(synth.polygon_area(p), rel=0.03)
    cx, cy = synth.polygon_centroid(p)
    assert math.hypot(o.centroid[0] - cx, o.centroid[1] - cy) < 1.0
    assert len(o.edges) == 4
    for e in o.edges:
        assert e.length == pytest.approx(64, abs=4)


@pytest.mark.parametrize("look", list(LOOKS))
@pytest.mark.parametrize("angle", [0, 20, 55, 90, 130, 200])
def test_ell_shape(look, angle):
    rng = np.random.default_rng(angle + 1)
    p = synth.ell(128, 128, 28, angle)
    scene = analyse(synth.draw(rng, [p], look=LOOKS[look]))
    (o,) = scene.objects
    ok, why = match(o.corners, p, 3.0)
    assert ok, why
    assert o.area == pytest.approx(synth.polygon_area(p), rel=0.03)
    cx, cy = synth.polygon_centroid(p)
    assert math.hypot(o.centroid[0] - cx, o.centroid[1] - cy) < 1.5
    # the thesis's boundary mean (8.11) is not the area centroid of an L
    assert o.attributes.boundary_centroid != o.centroid


@pytest.mark.parametrize("look", ["clean", "all"])
def test_several_objects_largest_first(look):
    rng = np.random.default_rng(5)
    polys = [synth.square(60, 60, 40, 10), synth.ell(170, 90, 26, -25), synth.rectangle(90, 190, 90, 30, 5)]
    scene = analyse(synth.draw(rng, polys, look=LOOKS[look]))
    assert len(scene.objects) == 3
    areas = [o.area for o in scene.objects]
    assert areas == sorted(areas, reverse=True)
    for p in polys:
        cx, cy = synth.polygon_centroid(p)
        o = min(scene.objects, key=lambda o: math.hypot(o.centroid[0] - cx, o.centroid[1] - cy))
        assert math.hypot(o.centroid[0] - cx, o.centroid[1] - cy) < 1.5
        assert o.area == pytest.approx(synth.polygon_area(p), rel=0.04)
        ok, why = match(o.corners, p, 3.0)
        assert ok, why


def test_window_sees_only_its_object():
    rng = np.random.default_rng(2)
    polys = [synth.square(60, 60, 40, 10), synth.square(180, 180, 40, 30)]
    img = synth.draw(rng, polys)
    scene = analyse(img, window=(140, 140, 80, 80))
    (o,) = scene.objects
    ok, why = match(o.corners, polys[1], 3.0)
    assert ok, why
    assert scene.window == (140, 140, 80, 80)


@pytest.mark.parametrize("angle", [0, 17, 40, 66])
@pytest.mark.parametrize("shape", ["square", "ell", "rectangle"])
def test_attributes_agree_with_opencv_moments(shape, angle):
    p = {"square": synth.square(64, 64, 50, angle), "ell": synth.ell(64, 64, 18, angle),
         "rectangle": synth.rectangle(64, 64, 80, 20, angle)}[shape]
    mask = np.zeros((128, 128), np.uint8)
    cv2.fillPoly(mask, [np.round(p).astype(np.int32)], 255)
    (b,) = find_boundaries(binarise(mask, 127), k=2)
    a = attributes(b)
    m = cv2.moments(b.reshape(-1, 1, 2))
    assert a.area == pytest.approx(abs(m["m00"]), abs=1e-6)
    assert a.area == pytest.approx(cv2.contourArea(b.reshape(-1, 1, 2)), abs=1e-6)
    assert a.centroid[0] == pytest.approx(m["m10"] / m["m00"], abs=1e-6)
    assert a.centroid[1] == pytest.approx(m["m01"] / m["m00"], abs=1e-6)
    assert a.perimeter == len(b)
    assert a.length == pytest.approx(cv2.arcLength(b.reshape(-1, 1, 2), True), rel=1e-6)
    assert a.compactness == pytest.approx(len(b) ** 2 / a.area)
    if shape == "rectangle":   # elongated: the boundary's axis is the region's axis (cv2 region moments)
        r = cv2.moments(mask, binaryImage=True)
        theta = 0.5 * math.degrees(math.atan2(2 * r["mu11"], r["mu20"] - r["mu02"]))
        assert abs((a.orientation_deg - theta + 90) % 180 - 90) < 1.0
        assert abs((a.orientation_deg - angle + 90) % 180 - 90) < 1.5
        assert a.eccentricity > 0.9
    if shape == "square":
        assert a.eccentricity < 0.15


def test_corner_filter_defaults_are_the_thesis_w10_a7():
    assert corner.__defaults__[:2] == (10, 7.0)


@pytest.mark.parametrize("angle", [0, 25, 45])
def test_corners_agree_with_approxpolydp(angle):
    # edges need more than w boundary points for the worm to see both ends apart (diagonal: ~1.4 w px)
    p = synth.ell(64, 64, 24, angle)
    mask = np.zeros((128, 128), np.uint8)
    cv2.fillPoly(mask, [np.round(p).astype(np.int32)], 255)
    (b,) = find_boundaries(binarise(mask, 127), k=2)
    ours = b[corner(b)]
    poly = cv2.approxPolyDP(b.reshape(-1, 1, 2), 2.0, True).reshape(-1, 2)
    assert len(ours) == len(poly) == 6
    for c in ours:
        assert float(np.min(np.hypot(*(poly - c).T))) <= 3.0


def test_circle_has_no_sharp_corners_but_curve_corners_when_asked():
    mask = np.zeros((128, 128), np.uint8)
    cv2.circle(mask, (64, 64), 45, 255, -1)
    (b,) = find_boundaries(binarise(mask, 127), k=2)
    assert corner(b).size == 0                                   # the thesis's setting: sharp only
    assert curvature(b).max() < 7
    curve = corner(b, t=40.0)
    assert 4 <= curve.size <= 20
    gaps = np.diff(np.concatenate([curve, curve[:1] + len(b)]))
    assert gaps.min() > 10                                       # spread round the circle


def test_deviation_corners_find_a_blunt_bend():
    """A very obtuse bend (170°) is too gentle for a = 7 but deviates from the chord."""
    pts = np.array([(10, 60), (60, 52), (110, 60), (110, 90), (10, 90)], float)
    mask = np.zeros((128, 128), np.uint8)
    cv2.fillPoly(mask, [pts.astype(np.int32)], 255)
    (b,) = find_boundaries(binarise(mask, 127), k=2)
    sharp = b[corner(b)]
    assert not any(math.hypot(*(c - (60, 52))) < 5 for c in sharp)
    dev = b[corner(b, e=3.0)]
    # reported at the worm's middle once the chord has strayed by e: within a worm's length past the bend
    assert any(math.hypot(*(c - (60, 52))) < 12 and c[1] < 57 for c in dev)
    assert len(dev) == 5


def test_edges_join_consecutive_corners_round_the_outline():
    p = synth.square(64, 64, 50, 20)
    mask = np.zeros((128, 128), np.uint8)
    cv2.fillPoly(mask, [np.round(p).astype(np.int32)], 255)
    (b,) = find_boundaries(binarise(mask, 127), k=2)
    idx = corner(b)
    es = edges(b, idx)
    assert len(es) == 4
    for e, nxt in zip(es, es[1:] + es[:1]):
        assert e.end == nxt.start
    angles = sorted((e.angle_deg - es[0].angle_deg) % 360 for e in es)
    np.testing.assert_allclose(angles, [0, 90, 180, 270], atol=3)
    assert edges(b, idx[:1]) == []


def test_tiny_outline_has_no_corners():
    b = np.array([[0, 0], [1, 0], [1, 1], [0, 1]])
    assert corner(b).size == 0
