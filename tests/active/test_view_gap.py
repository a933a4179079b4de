"""``view-gap``'s test of level and ``view-gap-edges`` (thesis §6.3, §7.5) on drawn frames.

The fake: a head at a height *h* mm above the table block's top face, its two cameras seeing the held block
above the table block.  Above the face's plane the face shows on top of the table block's outline,
:data:`BAND_PX_PER_MM` px of outline height per mm of height (diagnosis seeds: some 0.7 px per 3 mm step at
35-40 cm); level with it or below, nothing.  ``head-vertical(d)`` moves the head d mm (+ up) and refuses
below :attr:`FakeHead.floor`, as the cell's head does near the table.
"""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from somass.modules.active.seeing import shapes
from somass.modules.active.view_gap import column_height, height_ratio, view_gap, view_gap_edges
from somass.registry import ModuleFailure

CLOTH = (22, 22, 24)
WOOD = (60, 110, 170)
BAND_PX_PER_MM = 0.25


def _draw(polys) -> np.ndarray:
    img = np.full((400, 400, 3), CLOTH, np.uint8)
    for p in polys:
        cv2.fillConvexPoly(img, np.round(np.array(p, float) * 16).astype(np.int32), WOOD, cv2.LINE_AA, 4)
    return img


def _table(band: float):
    """The table block: 70 px wide, its front 64 px high, *band* px of top face above it."""
    return [(150, 236 - band), (220, 236 - band), (220, 300), (150, 300)]


HELD_V = [(150, 100), (220, 100), (220, 160), (185, 172), (150, 160)]    # its bottom a V: seen from below
HELD_FLAT = [(150, 100), (220, 100), (220, 164), (150, 164)]


class FakeHead:
    def __init__(self, h: float, held, floor: float = -200.0):
        self.h, self.held, self.floor = h, held, floor
        self.moves: list[float] = []

    def frame(self) -> np.ndarray:
        # from high above (here over 60 mm) the outline grows against its width as the head comes down
        band = BAND_PX_PER_MM * (max(self.h, 0.0) if self.h <= 60.0 else 120.0 - self.h)
        return _draw([self.held, _table(band)])


class FakeCamera:
    def __init__(self, head: FakeHead):
        self.head = head

    def grab(self, window=None, colour=False):
        return self.head.frame()


class FakeCtx:
    def __init__(self, head: FakeHead):
        self.head = head
        self.logs: list[str] = []

    def log(self, msg: str) -> None:
        self.logs.append(msg)

    def camera(self, name=None):
        return FakeCamera(self.head)

    def call(self, name: str, *args):
        if name == "get-two-blocks-stereo":
            found = sorted(shapes(self.head.frame()), key=lambda s: s.centroid[0])
            return {"left": found, "right": found}
        if name == "head-vertical":
            d = float(args[0])
            if self.head.h + d < self.head.floor:
                raise ModuleFailure("head-vertical", "the head refuses the step")
            self.head.h += d
            self.head.moves.append(d)
            return None
        raise AssertionError(f"unexpected call {name}")


@pytest.mark.parametrize("extra", [0.25, 0.5, 1.0, 2.75])
def test_the_outline_height_is_read_to_a_fraction_of_a_pixel(extra):
    base = _draw([_table(0.0)])
    taller = _draw([_table(extra)])
    (s0,), (s1,) = shapes(base), shapes(taller)
    h0, h1 = column_height(base, s0), column_height(taller, s1)
    assert h0 is not None and h1 is not None
    assert h1 - h0 == pytest.approx(extra, abs=0.12)


def test_the_height_ratio_falls_with_the_top_face_and_not_with_the_distance():
    img = _draw([_table(4.0)])
    (s,) = shapes(img)
    near = height_ratio(img, s)
    img0 = _draw([_table(0.0)])
    (s0,) = shapes(img0)
    level = height_ratio(img0, s0)
    # the same block level with the head, seen half as far: twice as big, the same ratio
    big = _draw([[(100, 172), (240, 172), (240, 300), (100, 300)]])
    (sb,) = shapes(big)
    assert near is not None and level is not None
    assert near - level == pytest.approx(4.0 / 70.0, abs=0.003)
    assert height_ratio(big, sb) == pytest.approx(level, abs=0.003)


@pytest.mark.parametrize("start", [6.0, 12.0, 20.0])
def test_view_gaps_fine_descent_stops_level_with_the_top_face(start):
    """The face shows 0.75 px of outline height a 3 mm step: the head ends within a step of its plane."""
    head = FakeHead(start, HELD_V)
    view_gap(FakeCtx(head))
    assert abs(head.h) <= 3.0 + 1e-9


@pytest.mark.parametrize("start", [55.0, 70.0, 105.0])
def test_view_gap_edges_stops_level_with_the_face_and_fails_by_name(start):
    """The held block's bottom never reads straight (a V, seen from below): the head stops once it is level
    with the table block's top face, not down by the table where head-vertical refuses, nor high above
    where the outline at first grows as the head comes down (from over 60 mm here)."""
    head = FakeHead(start, HELD_V, floor=-60.0)
    with pytest.raises(ModuleFailure) as exc:
        view_gap_edges(FakeCtx(head))
    assert exc.value.module == "view-gap-edges"
    assert "level with the table block's top face" in exc.value.reason
    assert abs(head.h) <= 20.0                  # within its 20 mm step of the plane
    assert head.h - 20.0 > head.floor


def test_view_gap_edges_that_see_straight_parallel_edges_stop_there():
    head = FakeHead(40.0, HELD_FLAT)
    assert view_gap_edges(FakeCtx(head)) == 0
    assert head.moves == []


def test_view_gap_edges_that_reach_the_floor_fail_by_name():
    head = FakeHead(70.0, HELD_V, floor=45.0)
    with pytest.raises(ModuleFailure) as exc:
        view_gap_edges(FakeCtx(head))
    assert exc.value.module == "view-gap-edges" and "could come no lower" in exc.value.reason
