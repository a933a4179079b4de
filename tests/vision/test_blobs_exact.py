"""The blob finder labels only the box round what is set, and gives the whole image's answer to the bit (§4.6).

``somass.vision.blobs.blobs_of`` labels the bounding box of the non-zero
pixels, not the whole frame, and rebuilds OpenCV's centroids from the box's
coordinate sums.  The oracle here is the plain way: label the whole (window
of the) image and add the window's corner, as ``find_blobs`` did before.
The same areas, boxes, means, centroids (``==`` on floats) and order, on
sparse and dense masks, odd and even corners, windows cut by the border, and
frames big enough for OpenCV's parallel labelling.
"""
import cv2
import numpy as np
import pytest

from somass.vision.blobs import Blob, blobs_of, find_blobs
from somass.vision.fingertips import find_tip, track_tip, window_around
from somass.vision.marker import colour, find_hand_marker
from somass.vision.motion import changed, find_moving


def whole(mask, values=None, window=None, min_area=1, max_area=None):
    """The plain blob finder: the whole window labelled, centroids as OpenCV gives them plus the window's corner."""
    x0 = y0 = 0
    m, vals = mask, values
    if window is not None:
        H, W = mask.shape[:2]
        x, y, w, h = (int(v) for v in window)
        x0, y0 = max(x, 0), max(y, 0)
        x1, y1 = min(x + w, W), min(y + h, H)
        if x1 <= x0 or y1 <= y0:
            return []
        m = mask[y0:y1, x0:x1]
        vals = values[y0:y1, x0:x1] if values is not None else None
    m8 = (m > 0).astype(np.uint8) if m.dtype != np.uint8 or m.max(initial=0) > 1 else m
    n, labels, stats, cents = cv2.connectedComponentsWithStats(m8, connectivity=8)
    out = []
    for i in range(1, n):
        area = int(stats[i, cv2.CC_STAT_AREA])
        if area < min_area or (max_area is not None and area > max_area):
            continue
        bx, by, bw, bh = (int(stats[i, j]) for j in (cv2.CC_STAT_LEFT, cv2.CC_STAT_TOP, cv2.CC_STAT_WIDTH,
                                                      cv2.CC_STAT_HEIGHT))
        mean = float(vals[by:by + bh, bx:bx + bw][labels[by:by + bh, bx:bx + bw] == i].mean()) \
            if vals is not None else 1.0
        out.append(Blob(centroid=(float(cents[i, 0]) + x0, float(cents[i, 1]) + y0), area=area,
                        bbox=(bx + x0, by + y0, bw, bh), mean=mean))
    out.sort(key=lambda b: -b.area)
    return out


def masks(seed, shape):
    """A few clumps (some of equal size, so the order of ties shows) and specks somewhere in a frame."""
    rng = np.random.default_rng(seed)
    h, w = shape
    m = np.zeros(shape, np.uint8)
    for _ in range(int(rng.integers(0, 6))):
        y, x = int(rng.integers(0, h)), int(rng.integers(0, w))
        m[y:y + int(rng.integers(1, 30)), x:x + int(rng.integers(1, 30))] = 1
    for _ in range(int(rng.integers(0, 3))):          # twin 2×2 squares: equal areas
        y, x = int(rng.integers(0, max(h - 2, 1))), int(rng.integers(0, max(w - 2, 1)))
        m[y:y + 2, x:x + 2] = 1
    speck = rng.random(shape) < rng.choice([0.0, 0.001, 0.05, 0.4])
    m[speck] = 1
    return m, rng.integers(0, 256, shape).astype(np.uint8)


WINDOWS = [None, (0, 0, 40, 40), (13, 7, 51, 33), (-9, -4, 30, 30), (100, 150, 400, 400), (2000, 0, 5, 5)]


@pytest.mark.parametrize("shape", [(1, 1), (7, 3), (90, 120), (512, 512)])
@pytest.mark.parametrize("seed", range(12))
def test_find_blobs_equals_labelling_the_whole_image(shape, seed):
    m, vals = masks(seed, shape)
    for window in WINDOWS:
        for values in (None, vals):
            for min_area, max_area in ((1, None), (4, 200)):
                assert find_blobs(m, values, window, min_area, max_area) == whole(m, values, window, min_area, max_area)
    assert find_blobs(m > 0, vals) == whole(m > 0, vals)                 # a bool mask
    assert find_blobs(m * 255, vals) == whole(m * 255, vals)             # a 0/255 mask


def test_blobs_of_takes_values_as_a_function_of_the_slices():
    m, vals = masks(3, (90, 120))
    asked = []

    def values(ys, xs):
        asked.append((ys, xs))
        return vals[ys, xs]

    assert blobs_of(m, values, (5, 9)) == blobs_of(m, vals, (5, 9))
    assert asked and all(isinstance(a, slice) and isinstance(b, slice) for a, b in asked)


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("open_size", [1, 3, 5])
def test_changed_equals_opening_the_whole_frame(seed, open_size):
    """changed() opens only round what passed the level; the whole frame's opening gives the same mask."""
    rng = np.random.default_rng(seed)
    d = np.zeros((120, 160), np.uint8)
    y, x = int(rng.integers(0, 110)), int(rng.integers(0, 150))
    d[y:y + 25, x:x + 25] = rng.integers(0, 80, (25, 25))[: 120 - y, : 160 - x]
    d[rng.random(d.shape) < 0.01] = 200
    if seed == 0:
        d[:] = 0
    if seed == 1:
        d[0:4, 0:4] = 255         # at the image's corner: the border rule of the whole frame
    _, ref = cv2.threshold(d, 30, 1, cv2.THRESH_BINARY)
    if open_size > 1:
        ref = cv2.morphologyEx(ref, cv2.MORPH_OPEN, np.ones((open_size, open_size), np.uint8))
    got = changed(d, 30, open_size)
    assert got.dtype == ref.dtype and np.array_equal(got, ref)


@pytest.mark.parametrize("seed", range(6))
def test_find_moving_equals_the_whole_frame_way(seed):
    rng = np.random.default_rng(seed)
    a = rng.integers(20, 40, (240, 320)).astype(np.uint8)
    b = a.copy()
    y, x = int(rng.integers(0, 200)), int(rng.integers(0, 280))
    b[y:y + 30, x:x + 30] = 200
    for window in (None, (x - 10, y - 10, 25, 25), (0, 0, 5, 5)):
        got = find_moving(a, b, window=window)
        d = cv2.absdiff(a, b)
        _, m = cv2.threshold(d, 30, 1, cv2.THRESH_BINARY)
        m = cv2.morphologyEx(m, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
        blobs = whole(m, d, window, 20)
        if not blobs:
            assert got is None
            continue
        assert got is not None and got.blobs == tuple(blobs)


@pytest.mark.parametrize("seed", range(6))
def test_tips_and_marker_equal_the_whole_frame_way(seed):
    """find_tip and track_tip threshold only their window; find_hand_marker scores only round its blobs."""
    rng = np.random.default_rng(seed)
    g = rng.integers(0, 120, (200, 260)).astype(np.uint8)
    y, x = int(rng.integers(20, 160)), int(rng.integers(20, 220))
    g[y:y + 8, x:x + 6] = 240
    g[y + 3:y + 12, x + 14:x + 19] = 230
    win = (x - 15, y - 15, 40, 40)
    t = 150
    ref = [b for b in whole(g > t, g, win, 4) if b.mean >= 90]
    got = find_tip(g, win, threshold=t)
    if ref:
        top = max(b.mean for b in ref)
        assert got == max([b for b in ref if b.mean >= top - 0.1 * (top - t)], key=lambda b: b.centroid[1])
    else:
        assert got is None
    prev = Blob(centroid=(x + 2.5, y + 3.5), area=48, bbox=(x, y, 6, 8), mean=240.0)
    for size in ((40, 40), (24, 24)):       # track_tip's window and choice, the whole frame's way
        win = window_around(prev.centroid, size, (g.shape[1], g.shape[0]))
        half = 0.5 * float(np.hypot(*size))
        best, score = None, 0.3
        for b in whole(g > t, g, win, 4):
            s = prev.similarity(b) * max(0.0, 1.0 - float(np.hypot(b.centroid[0] - prev.centroid[0],
                                                                   b.centroid[1] - prev.centroid[1])) / half)
            if s > score:
                best, score = b, s
        assert best is not None and track_tip(g, prev, t, size) == best
    bgr = rng.integers(0, 90, (200, 260, 3)).astype(np.uint8)
    bgr[y:y + 9, x:x + 9] = (40, 220, 30)
    mc = colour("green")
    for window in (None, win, (0, 0, 10, 10)):
        blobs = whole(mc.classify(bgr), mc.score(bgr), window, 6)
        assert find_hand_marker(bgr, mc, window=window) == (blobs[0] if blobs else None)
