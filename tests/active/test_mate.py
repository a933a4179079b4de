"""``mate-blocks`` on a fake cell (thesis §6.7, figure 6-7): it lowers the block at 3 mm/s, watching the gap in a
40 × 40 window, and stops within its threshold; a descent stopped by contact is a mating; no gap, a named failure.

The fake: an arm whose zed moves at its speed (1 unit = 1 mm) and stops on the block below, a clock, and a
right camera that sees the held block's bottom and the table block's top across a band of columns,
``PX_PER_MM`` pixels per mm, the edges anti-aliased (a row partly wood is partly red).
"""
from __future__ import annotations

import numpy as np
import pytest

from somass.context import Context
from somass.devices import Cell
from somass.modules.active.seeing import Shape
from somass.modules.active.state import BlockServo
from somass.modules.active.tracking import Track
from somass.modules.stereo.views import Calibration
from somass.registry import ModuleFailure

PX_PER_MM = 2.0
TABLE_TOP = 300.0        # image row of the table block's top
COLS = (200, 260)        # the columns both blocks span
WOOD = np.array([60, 110, 170], np.float32)
CLOTH = np.array([22, 22, 24], np.float32)


class FakeWorld:
    def __init__(self, gap_mm: float, skew_px: float = 0.0):
        self.now = 0.0
        self.gap = gap_mm                # mm between the held block's bottom and the table block's top
        self.skew = skew_px              # pixels of gap the view hides (a head not quite level)
        self.speed = 100.0
        self.m3 = 100.0
        self.target = 100.0
        self.speeds: list[float] = []

    def advance(self, dt: float) -> None:
        step = 0.001
        while dt > 1e-12:
            h = min(step, dt)
            if self.m3 != self.target:
                d = max(-self.speed * h, min(self.speed * h, self.target - self.m3))
                if self.gap + d < 0.0:              # the force-limited z: stopped on the block below
                    d = -self.gap
                    self.target = self.m3 + d
                self.m3 += d
                self.gap += d
            self.now += h
            dt -= h


class FakeArm:
    def __init__(self, w: FakeWorld):
        self.w = w

    @property
    def speed(self):
        return self.w.speed

    @speed.setter
    def speed(self, v):
        self.w.speed = float(v)

    def move_motors(self, dm1=0.0, dm2=0.0, dm3=0.0):
        self.w.speeds.append(self.w.speed)
        self.w.target = self.w.m3 + dm3

    def motors(self):
        return (0.0, 0.0, self.w.m3, 0.0)

    def rotate(self, angle):
        pass

    @property
    def moving(self):
        return abs(self.w.target - self.w.m3) > 1e-9

    def wait(self):
        while self.moving:
            self.w.advance(0.01)

    def stop(self):
        self.w.target = self.w.m3

    # the Arm side mate-blocks does not use
    def move_to(self, location):
        raise AssertionError("mate-blocks moves motors only")

    def move(self, dx=0.0, dy=0.0, dz=0.0):
        raise AssertionError("mate-blocks moves motors only")

    def pitch(self, angle):
        raise AssertionError

    def here(self):
        raise AssertionError


class FakeClock:
    def __init__(self, w):
        self.w = w

    @property
    def now(self):
        return self.w.now

    def sleep(self, dt):
        self.w.advance(dt)


class FakeCamera:
    size = (512, 512)
    period = 0.04

    def __init__(self, w: FakeWorld):
        self.w = w
        self.windows = 0

    def grab(self, window=None, colour=False):
        x, y, ww, hh = window if window is not None else (0, 0, 512, 512)
        self.w.advance(self.period * max(1 / 16, ww * hh / 512 ** 2))
        if window is not None:
            self.windows += 1
        rows = np.arange(y, y + hh, dtype=np.float32)
        bottom = TABLE_TOP - max(self.w.gap * PX_PER_MM - self.w.skew, 0.0)
        held = np.clip(bottom - rows, 0.0, 1.0) * (rows >= 100)          # wood above its bottom edge
        table = np.clip(rows + 1.0 - TABLE_TOP, 0.0, 1.0) * (rows < 360)  # wood from the table block's top
        cover = np.clip(held + table, 0.0, 1.0)[:, None, None]
        img = np.empty((hh, ww, 3), np.float32)
        img[:] = CLOTH
        cols = np.arange(x, x + ww)
        inside = (cols >= COLS[0]) & (cols < COLS[1])
        img[:, inside] = cover * WOOD + (1.0 - cover) * CLOTH
        return img.astype(np.uint8)


class Gripper:
    holding = True
    width = 40.0

    def open(self):
        pass

    def close(self):
        pass

    def wait(self):
        pass


def shape(top, bottom) -> Shape:
    x0, x1 = COLS
    poly = np.array([[x0, top], [x1, top], [x1, bottom], [x0, bottom]], float)
    return Shape((0.5 * (x0 + x1), 0.5 * (top + bottom)), (x1 - x0) * (bottom - top),
                 (x0, int(top), x1 - x0, int(bottom - top)), poly, (1.0, 1.0, 0.0))


def setup(gap_mm: float, skew: float = 0.0, j_scale: float = 1.0):
    w = FakeWorld(gap_mm, skew)
    arm, cam = FakeArm(w), FakeCamera(w)
    cell = Cell(FakeClock(w), arm, Gripper(), cameras={"left": cam, "right": cam}, name="fake")
    full = np.zeros((4, 3))
    full[3, 2] = full[2, 2] = -PX_PER_MM * j_scale  # m3 up moves the image up, PX_PER_MM pixels per mm
    cal = Calibration(full[:3], full, np.eye(3), np.zeros((3, 4)), 1.0)
    held = shape(100.0, TABLE_TOP - gap_mm * PX_PER_MM)
    table = shape(TABLE_TOP, 360.0)
    servo = BlockServo({"left": Track(held), "right": Track(held)}, {"left": Track(table), "right": Track(table)},
                       cal)
    return w, cam, Context(cell), servo


@pytest.mark.parametrize("gap_mm", [6.0, 15.0, 30.0])
@pytest.mark.parametrize("threshold", [1.0, 2.0])
def test_it_stops_within_its_threshold_at_3_mm_per_s(gap_mm, threshold):
    w, cam, ctx, servo = setup(gap_mm)
    seen = ctx.call("mate-blocks", servo, threshold)
    assert seen < threshold
    assert 0.0 <= w.gap * PX_PER_MM < threshold + 0.5           # a frame's travel at 3 mm/s is 0.0075 mm
    assert w.speeds == [3.0] and w.speed == 100.0               # slowly, and the speed given back
    assert not FakeArm(w).moving and cam.windows > 5
    assert servo.mate_time == pytest.approx((gap_mm - w.gap) / 3.0, rel=0.1)
    assert servo.mate_frames == cam.windows


@pytest.mark.parametrize("j_scale", [0.5, 0.7, 1.4])
def test_it_stops_by_sight_with_js_vertical_column_off(j_scale):
    """J's vertical column 30-50 % off (its pixels per unit of m3): the rate the gap closes at is taken from
    the gap as read, so the looks stay close enough, and the closed gap is still taken for the gap; the hand
    is stopped by sight, not by the block below (diagnosis seeds 205-209, the last looks reading 6 px)."""
    w, cam, ctx, servo = setup(18.0, j_scale=j_scale)
    seen = ctx.call("mate-blocks", servo, 1.0)
    assert 0.0 < seen < 1.0
    assert 0.0 < w.gap * PX_PER_MM < 1.5


def test_a_descent_stopped_by_the_block_below_is_a_mating():
    """A view that shows a dark line 2.5 px wide where the blocks meet never sees the gap under 1 px: the force-limited z stops the hand on the
    block, short of where it was sent, and that is the gap closed."""
    w, _, ctx, servo = setup(10.0, skew=-2.5)
    assert ctx.call("mate-blocks", servo, 1.0) == 0.0
    assert w.gap == pytest.approx(0.0, abs=1e-9)


def test_no_gap_in_view_is_a_named_failure():
    w, _, ctx, servo = setup(10.0)
    servo.table["right"] = Track(shape(470.0, 500.0))
    servo.held["right"] = Track(shape(100.0, 460.0))
    w.gap = 0.0
    with pytest.raises(ModuleFailure, match="mate-blocks: the gap is not seen"):
        ctx.call("mate-blocks", servo, 1.0)
