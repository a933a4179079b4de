"""``calibrate`` recovers a known linear map exactly, on a fake cell with no simulator (thesis §5.2, eq. 5.6).

The fake arm's motors move two white squares in two fake cameras by an
exactly linear map F (pixels per motor unit): the hand's image is
(x_L, x_R, y_L, y_R) = base + F m.  ``calibrate`` must find J = F's first
three rows to rounding, keep the moves and vectors it was made from, double a
move too small to see, and refuse a map whose moves look alike.
"""
from __future__ import annotations

import numpy as np
import pytest

from somass.context import Context
from somass.devices import Cell, MotorArm
from somass.modules.stereo.calibrate import MAX_CONDITION, jacobian, updated
from somass.modules.stereo.views import Calibration
from somass.registry import ModuleFailure

from .fakes import FakeArm, FakeClock, FakeGripper

BASE = np.array([200.0, 300.0, 150.0, 160.0])
SIDE = 8      # px, a fingertip square
SPREAD = 20   # px from the tool point's image to each tip


class FakeCamera:
    """Black frames with two white squares SPREAD px either side of the tool point's image."""

    def __init__(self, arm, F, rows):
        self.arm, self.F, self.rows = arm, F, rows
        self.size = (512, 512)
        self.period = 0.04

    def grab(self, window=None, colour=False):
        img = np.zeros((512, 512, 3), np.uint8)
        p = BASE + self.F @ self.arm.m
        x, y = p[self.rows[0]], p[self.rows[1]]
        for dx in (-SPREAD, SPREAD):
            x0, y0 = int(round(x + dx - SIDE / 2)), int(round(y - SIDE / 2))
            img[y0:y0 + SIDE, x0:x0 + SIDE] = 250
        return img


def fake_ctx(F):
    arm = FakeArm()
    cams = {"left": FakeCamera(arm, F, (0, 2)), "right": FakeCamera(arm, F, (1, 3))}
    return Context(Cell(FakeClock(), arm, FakeGripper(), cameras=cams, name="fake")), arm


def hand_at(ctx):
    from somass.modules.stereo.find_hand import _pair
    from somass.modules.stereo.seeing import white_blobs, white_mask
    from somass.modules.stereo.views import StereoHand
    frames = {c: ctx.camera(c).grab(colour=True) for c in ("left", "right")}
    return StereoHand({c: _pair(white_blobs(f), white_mask(f)) for c, f in frames.items()})


#: Maps whose products with the calibration steps (2°, 2°, 12 mm) are whole pixels, so the squares land exactly.
MAPS = [
    np.array([[5.0, 4.0, 0.0], [4.0, -3.0, 0.25], [0.5, -1.5, -1.0], [1.0, 0.5, -1.25]]),
    np.array([[-6.0, 3.0, 0.5], [2.5, 5.0, -0.25], [1.0, 1.5, -1.5], [0.0, 2.0, -1.0]]),
]


@pytest.mark.parametrize("F", MAPS)
def test_calibrate_recovers_a_linear_map_exactly(F):
    ctx, arm = fake_ctx(F)
    assert isinstance(arm, MotorArm)
    start = hand_at(ctx)
    cal, hand = ctx.call("calibrate", start)
    np.testing.assert_allclose(cal.J, F[:3], atol=1e-9)
    np.testing.assert_allclose(cal.full, F, atol=1e-9)
    np.testing.assert_allclose(cal.moves, np.diag([2.0, 2.0, 12.0]))
    np.testing.assert_allclose(cal.vectors, (F @ np.diag([2.0, 2.0, 12.0])).T, atol=1e-9)
    np.testing.assert_allclose(hand.image - start.image, F @ arm.m, atol=1e-9)   # the hand is where the moves left it
    assert 1.0 <= cal.condition <= MAX_CONDITION


def test_a_move_too_small_to_see_is_doubled():
    F = np.array([[5.0, 2.5, 0.0], [4.0, -1.0, 0.0], [0.5, -0.5, -0.25], [1.0, 0.5, -0.25]])   # 12 mm of m3: 4 px
    ctx, arm = fake_ctx(F)
    cal, _ = ctx.call("calibrate", hand_at(ctx))
    assert cal.moves[2, 2] == 48.0           # 12 -> 24 -> 48 mm, 12 px
    np.testing.assert_allclose(cal.J, F[:3], atol=1e-9)


def test_moves_that_look_alike_are_refused_by_name():
    F = np.array([[5.0, 5.0, 0.0], [4.0, 4.0, 0.25], [0.5, 0.5, -1.0], [1.0, 1.0, -1.25]])    # m1 and m2 alike
    ctx, _ = fake_ctx(F)
    with pytest.raises(ModuleFailure, match="calibrate: J is ill-conditioned"):
        ctx.call("calibrate", hand_at(ctx))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_moves_need_not_be_along_the_axes(seed):
    rng = np.random.default_rng(seed)
    J = rng.normal(0.0, 5.0, (4, 3))
    moves = rng.normal(0.0, 3.0, (3, 3))
    np.testing.assert_allclose(jacobian(moves, (J @ moves.T).T), J, atol=1e-9)


def test_an_observed_move_updates_j_along_it_only():
    F = MAPS[0]
    cal = Calibration(F[:3], F, np.eye(3), F.T[:3], 2.0)
    seen = F @ np.array([0.0, 0.0, -10.0]) + np.array([3.0, -2.0, 0.0, 1.0])   # the vertical looks turned here
    new = updated(cal, [0.0, 0.0, -10.0], seen)
    np.testing.assert_allclose(new.full @ np.array([0.0, 0.0, -10.0]), seen)
    np.testing.assert_allclose(new.full[:, :2], F[:, :2])
