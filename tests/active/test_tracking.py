"""Tracking the most similar shape through a merge and a split (thesis §6.8), the axis of eccentricity (§6.5),
and the gap read to a fraction of a pixel (§6.7), on drawn frames."""
from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from somass.modules.active.seeing import bottom_pair, gap_band, gap_rows, shapes
from somass.modules.active.tracking import Track, follow, refind

WOOD = (60, 110, 170)      # BGR: red well above blue, as the blocks' wood
CLOTH = (22, 22, 24)


def frame(*boxes, size=(320, 240)):
    """A cloth frame with wooden axis-aligned boxes (x, y, w, h) drawn on it."""
    img = np.full((size[1], size[0], 3), CLOTH, np.uint8)
    for x, y, w, h in boxes:
        cv2.rectangle(img, (x, y), (x + w - 1, y + h - 1), WOOD, -1)
    return img


def test_two_boxes_are_two_shapes_left_to_right():
    found = shapes(frame((40, 80, 50, 50), (200, 90, 40, 40)))
    assert [s.centroid[0] for s in found] == pytest.approx([64.5, 219.5])
    assert [s.area for s in found] == [2500, 1600]


def test_merge_then_split_comes_back_to_the_target():
    """Two blocks drift together, merge into one outline, and separate: the track follows the merged shape and
    returns to the block it was following, not to the bigger piece (§6.8)."""
    small, big = (100, 100, 40, 40), (150, 95, 60, 60)
    t = Track(min(shapes(frame(small, big)), key=lambda s: s.area))
    events = []
    for dx in (0, 6, 12, 16, 8, 0):            # the small block moves right into the big one, then back
        s = (small[0] + dx, small[1], small[2], small[3])
        t = follow(t, shapes(frame(s, big)))
        assert t is not None
        events.append(t.event)
    assert "merged" in events and events.index("merged") < events.index("split")
    assert t.shape.area == pytest.approx(1600, rel=0.05) and not t.merged
    assert t.centroid[0] == pytest.approx(120, abs=1.0)


@pytest.mark.parametrize("target_first", [True, False])
def test_the_most_similar_shape_is_kept_among_several(target_first):
    a, b = (60, 60, 40, 40), (120, 60, 80, 30)
    t = Track(shapes(frame(a))[0])
    found = shapes(frame(a, b)) if target_first else shapes(frame(b, a))
    assert follow(t, found).shape.area == 1600


def test_a_lost_target_is_searched_for_over_the_whole_frame():
    t = Track(shapes(frame((40, 40, 40, 40)))[0])
    moved = shapes(frame((250, 180, 40, 40)))
    assert follow(t, moved) is None                      # too far from where it was for the window search
    calls = []
    got = refind(t, [], lambda: calls.append(1) or moved)
    assert calls == [1] and got.event == "refound" and got.centroid == pytest.approx((269.5, 199.5))
    assert refind(t, [], lambda: []) is None


@pytest.mark.parametrize("angle", [-60.0, -30.0, 0.0, 30.0, 75.0])
def test_the_axis_of_eccentricity_of_an_elongated_shape(angle):
    img = np.full((240, 320, 3), CLOTH, np.uint8)
    box = cv2.boxPoints(((160, 120), (120, 30), angle)).astype(np.int32)
    cv2.fillConvexPoly(img, box, WOOD)
    s = shapes(img)[0]
    d = (s.axis_deg - angle + 90.0) % 180.0 - 90.0
    assert abs(d) < 1.0 and s.elongation > 3.0


@pytest.mark.parametrize("gap", [0.0, 0.5, 1.0, 2.5, 6.0])
@pytest.mark.parametrize("lower_light", [1.0, 0.82])
def test_the_gap_is_read_to_a_fraction_of_a_pixel(gap, lower_light):
    """Two wooden bands with a dark gap between them, the gap's edges anti-aliased (drawn 8x finer); the
    lower block's face lit as brightly, or 18 % less (diagnosis seed 205's side view: its rows counted as
    part of the gap against the upper block's level, 4.8 px read for 1)."""
    k = 8
    h = 40 * k
    img = np.full((h, 40 * k, 3), CLOTH, np.uint8)
    top = int(round(15 * k))
    lower = tuple(int(round(c * lower_light)) for c in WOOD)
    cv2.rectangle(img, (0, 0), (40 * k - 1, top - 1), WOOD, -1)
    cv2.rectangle(img, (0, top + int(round(gap * k))), (40 * k - 1, h - 1), lower, -1)
    win = cv2.resize(img, (40, 40), interpolation=cv2.INTER_AREA)
    assert gap_band(win) == pytest.approx(gap, abs=0.35)


def test_no_gap_is_read_in_a_window_without_both_blocks():
    img = frame((0, 0, 40, 15), size=(40, 40))
    assert gap_band(img) is None
    assert gap_rows(frame((0, 0, 40, 10), (0, 25, 40, 15), size=(40, 40))) == pytest.approx(15.0)


def test_the_bottom_edges_meet_at_the_lowest_corner():
    img = np.full((240, 320, 3), CLOTH, np.uint8)
    hexagon = np.array([[120, 80], [170, 60], [220, 80], [220, 150], [170, 175], [120, 150]], np.int32)
    cv2.fillConvexPoly(img, hexagon, WOOD)
    edges = bottom_pair(shapes(img)[0])
    assert len(edges) == 2
    slopes = sorted(math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])) % 180.0 for a, b in edges)
    assert slopes[0] == pytest.approx(26.6, abs=3.0) and slopes[1] == pytest.approx(180 - 26.6, abs=3.0)
