"""The observer tracer and the start scan (§8.3) against findContours and exact cases."""
import cv2
import numpy as np
import pytest

from somass.vision import synth
from somass.vision.attributes import signed_area
from somass.vision.trace import binarise, find_boundaries, start_candidates, trace


def is_closed_8_connected(b):
    d = np.abs(np.diff(np.vstack([b, b[:1]]), axis=0))
    return bool(np.all(d.max(axis=1) == 1))


def cv_outer(mask):
    cs, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    return [c.reshape(-1, 2) for c in cs]


def same_cycle(a, b):
    """a equals b up to the start point and the direction of travel."""
    if len(a) != len(b):
        return False
    for seq in (b, b[::-1]):
        i = np.flatnonzero((seq == a[0]).all(axis=1))
        for k in i:
            if np.array_equal(np.roll(seq, -k, axis=0), a):
                return True
    return False


SHAPES = {
    "square": [synth.square(40, 40, 30, 0)],
    "rotated square": [synth.square(40, 40, 30, 27)],
    "diamond": [synth.square(40, 40, 30, 45)],
    "ell": [synth.ell(40, 40, 12, 15)],
    "rectangle": [synth.rectangle(40, 40, 50, 14, -62)],
    "triangle": [np.array([(10, 60), (70, 55), (30, 8)], float)],
}


@pytest.mark.parametrize("name", list(SHAPES))
def test_tracer_equals_findcontours_on_solid_shapes(name):
    mask = np.zeros((80, 80), np.uint8)
    for p in SHAPES[name]:
        cv2.fillPoly(mask, [np.round(p).astype(np.int32)], 255)
    ours = find_boundaries(binarise(mask, 127), k=2)
    theirs = cv_outer(mask > 127)
    assert len(ours) == len(theirs) == 1
    assert is_closed_8_connected(ours[0])
    assert same_cycle(ours[0], theirs[0])


@pytest.mark.parametrize("seed", range(12))
def test_tracer_matches_findcontours_on_random_blobs(seed):
    """Random smooth blobs (no one-pixel necks): the same outer boundary, point for point."""
    rng = np.random.default_rng(seed)
    field = cv2.GaussianBlur(rng.random((70, 70)), (0, 0), 4)
    mask = (field > np.quantile(field, 0.6)).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    ours = find_boundaries(binarise(mask * 255, 127), k=0)
    theirs = [c for c in cv_outer(mask) if len(c) > 2]
    assert len(ours) == len(theirs)
    for b in ours:
        assert is_closed_8_connected(b)
        assert any(same_cycle(b, c) for c in theirs)


@pytest.mark.parametrize("seed", range(6))
def test_tracer_reports_every_outer_boundary_pixel_of_noisy_masks(seed):
    """On ragged masks (necks, spurs) the list is still closed, 8-connected, and visits exactly findContours' pixels."""
    rng = np.random.default_rng(100 + seed)
    mask = np.zeros((60, 60), np.uint8)
    cv2.circle(mask, (30, 30), 18, 1, -1)
    mask[rng.random(mask.shape) < 0.12] ^= 1
    mask[:, :2] = mask[:, -2:] = 0
    lab_n, lab = cv2.connectedComponents(mask, connectivity=8)
    big = np.argmax(np.bincount(lab.ravel())[1:]) + 1
    mask = (lab == big).astype(np.uint8)
    b = find_boundaries(binarise(mask * 255, 127), k=0, max_objects=1)[0]
    c = cv_outer(mask)[0]
    assert is_closed_8_connected(b)
    assert set(map(tuple, b)) == set(map(tuple, c))


def test_single_pixel_and_trace_errors():
    img = np.zeros((5, 5), np.uint8)
    img[2, 2] = 255
    b = binarise(img, 10)
    np.testing.assert_array_equal(trace(b, (2, 2)), [[2, 2]])
    with pytest.raises(ValueError, match="not an object pixel"):
        trace(b, (0, 0))


def test_objects_touching_the_frame_edge_are_traced():
    img = np.zeros((20, 20), np.uint8)
    img[0:8, 0:20] = 255
    (b,) = find_boundaries(binarise(img, 10), k=2)
    assert is_closed_8_connected(b)
    assert b[:, 0].min() == 0 and b[:, 0].max() == 19 and b[:, 1].min() == 0 and b[:, 1].max() == 7


@pytest.mark.parametrize("k", [1, 2, 3, 5])
def test_start_scan_rejects_objects_not_wider_than_k(k):
    img = np.zeros((60, 80), np.uint8)
    img[10:40, 10:40] = 255                    # the part
    img[5:50, 50:50 + k] = 255                 # a thin vertical stroke, k wide
    for (y, x) in [(45, 5), (52, 30), (20, 70)]:
        img[y:y + k, x:x + k] = 255            # k×k specks
    found = find_boundaries(binarise(img, 100), k=k)
    assert len(found) == 1
    assert found[0][:, 0].min() == 10 and found[0][:, 0].max() == 39
    # with k one less, the stroke and the specks count (a single pixel is never an outline)
    assert len(find_boundaries(binarise(img, 100), k=k - 1)) == (5 if k > 1 else 2)


def test_start_candidates_are_run_starts_longer_than_k():
    img = np.zeros((3, 12), np.uint8)
    img[1, 1:3] = 255       # run of 2
    img[1, 5:10] = 255      # run of 5
    b = binarise(img, 100)
    starts = start_candidates(b, 2)
    ys, xs = np.divmod(starts, b.width)
    assert list(zip((xs - 1).tolist(), (ys - 1).tolist())) == [(5, 1)]


def test_holes_are_not_objects_nor_what_lies_in_them():
    img = np.zeros((60, 60), np.uint8)
    cv2.rectangle(img, (5, 5), (50, 50), 255, -1)
    cv2.rectangle(img, (15, 15), (40, 40), 0, -1)      # a hole
    cv2.rectangle(img, (22, 22), (30, 30), 255, -1)    # an object inside it
    found = find_boundaries(binarise(img, 100), k=2)
    assert [len(f) for f in found] == [180]


def test_a_hole_met_before_its_object_is_not_an_object():
    """A thin diamond ring (every row run 1 px) with a thick block inside its right corner: the first
    run wider than k starts right of the hole, so the scan meets the hole's edge first.  It winds the
    wrong way and is dropped; nothing is reported (the thin ring itself is below the width check)."""
    img = np.zeros((60, 60), np.uint8)
    pts = np.array([(30, 5), (55, 30), (30, 55), (5, 30)], np.int32)
    cv2.polylines(img, [pts], True, 255, 1, lineType=cv2.LINE_8)
    block = np.zeros_like(img)
    cv2.fillPoly(block, [np.array([(38, 14), (55, 30), (38, 46)], np.int32)], 255)
    img |= block
    found = find_boundaries(binarise(img, 100), k=3)
    assert found == []
    assert len(find_boundaries(binarise(img, 100), k=0)) == 1      # with k = 0 the ring's top starts a trace


def test_several_objects_in_scan_order():
    img = np.zeros((100, 100), np.uint8)
    cv2.rectangle(img, (60, 10), (90, 30), 255, -1)
    cv2.circle(img, (30, 50), 15, 255, -1)
    cv2.rectangle(img, (50, 70), (70, 95), 255, -1)
    found = find_boundaries(binarise(img, 100), k=3)
    assert len(found) == 3
    assert [int(f[:, 1].min()) for f in found] == sorted(int(f[:, 1].min()) for f in found)


@pytest.mark.parametrize("window", [(20, 10, 40, 45), (0, 0, 100, 100), (35, 25, 30, 20)])
def test_window_reports_full_frame_coordinates(window):
    img = np.zeros((100, 100), np.uint8)
    cv2.rectangle(img, (30, 20), (55, 45), 255, -1)
    whole = find_boundaries(binarise(img, 100), k=2)
    part = find_boundaries(binarise(img, 100, window=window), k=2)
    x, y, w, h = window
    if x <= 30 and y <= 20 and x + w > 55 and y + h > 45:
        assert len(part) == 1 and same_cycle(part[0], whole[0])
    else:   # the window cuts the square: the outline is the visible piece, inside the window
        assert len(part) == 1
        assert part[0][:, 0].min() >= x and part[0][:, 0].max() < x + w
        assert part[0][:, 1].min() >= y and part[0][:, 1].max() < y + h


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.2, 0.8), st.integers(8, 40), st.integers(8, 40))
def test_property_every_outline_is_a_closed_8_connected_findcontours_boundary(seed, density, w, h):
    """Random masks: each outline found is closed and 8-connected, winds clockwise, and its pixels
    are exactly the outer-boundary pixels findContours reports for that component."""
    rng = np.random.default_rng(seed)
    mask = (rng.random((h, w)) < density).astype(np.uint8)
    found = find_boundaries(binarise(mask * 255, 127), k=0)
    cs = [set(map(tuple, c)) for c in cv_outer(mask)]
    n, lab = cv2.connectedComponents(mask, connectivity=8)
    for b in found:
        if len(b) > 1:
            assert is_closed_8_connected(b)
        pixels = set(map(tuple, b))
        assert pixels in cs
        assert signed_area(b) >= 0
        comp = lab[b[0][1], b[0][0]]
        assert all(lab[y, x] == comp for x, y in b)
