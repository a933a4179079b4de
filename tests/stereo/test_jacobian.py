"""Where J comes from (thesis §5.2, §5.7, §9.2): once per pick, updated on the run, Domingo's stored grid.

On exact linear maps, no simulator: each strategy's ``at`` and ``seen`` are
checked against what the strategy says it does, the grid's trilinear
interpolation reproduces a J that varies linearly over the grid exactly,
Domingo's 10 % smoothness rule is found broken where it is broken, and the
calibration pass visits every node one spacing at a time.
"""
from __future__ import annotations

import numpy as np
import pytest

from somass.geometry import Transform
from somass.modules.stereo.grid import axes, snake
from somass.modules.stereo.jacobian import Broyden, Grid, JacobianGrid, JacobianStrategy, Once
from somass.modules.stereo.calibrate import calibration_moves
from somass.modules.stereo.views import Calibration, CameraTips

F = np.array([[7.0, 6.0, -0.1], [10.0, 4.0, -0.2], [1.0, 0.1, -1.5], [-0.6, -0.9, -1.6]])


def cal(full=F) -> Calibration:
    return Calibration(full[:3].copy(), full.copy(), np.eye(3), full.T.copy(), 2.0)


class FakeArm:
    def __init__(self, at):
        self.at = at

    def here(self):
        return Transform.xyz_rz(*self.at, 0.0)


@pytest.mark.parametrize("strategy", [Once(), Broyden()])
def test_the_calibrating_strategies_calibrate_and_keep_j_where_the_hand_is(strategy):
    assert isinstance(strategy, JacobianStrategy) and strategy.calibrates
    c = cal()
    assert strategy.at(c, FakeArm((0, 0, 0))) is c


def test_once_never_changes_j():
    c = cal()
    assert Once().seen(c, [5.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]) is c


def test_broyden_learns_a_move_that_j_mispredicted():
    truth = F.copy()
    truth[:, 0] *= 1.3                      # the m1 column is 30 % longer than J thinks
    move = np.array([4.0, 0.0, 0.0])
    c = Broyden().seen(cal(), move, truth @ move)
    assert np.allclose(c.full @ move, truth @ move)
    assert np.allclose(c.full[:, 1:], F[:, 1:])          # only along the move


@pytest.mark.parametrize("m1, scale, kept", [
    (0.5, 1.3, True),       # 3.6 px: too small to tell the map from a pixel of noise
    (4.0, 2.0, True),       # twice what J predicted: not the map (a landing error, a knock)
    (4.0, 1.3, False),      # 30 % off: learnt
])
def test_broyden_ignores_moves_too_small_or_too_surprising(m1, scale, kept):
    move = np.array([m1, 0.0, 0.0])
    c0 = cal()
    c = Broyden().seen(c0, move, scale * (F @ move))
    assert (c is c0) == kept


def linear_grid(slope: float = 0.001):
    """A grid whose J varies linearly with x, y, z (trilinear interpolation is then exact)."""
    ax = axes((-100.0, 275.0, 70.0), (100.0, 425.0, 170.0))
    shape = tuple(len(a) for a in ax)
    full = np.zeros(shape + (4, 3))
    for i, x in enumerate(ax[0]):
        for j, y in enumerate(ax[1]):
            for k, z in enumerate(ax[2]):
                full[i, j, k] = F * (1.0 + slope * (x + 0.5 * (y - 350.0) - 0.3 * (z - 120.0)))
    return JacobianGrid(ax, full, np.ones(shape), 0), ax


def test_the_grid_has_five_cm_between_nodes_and_its_ends():
    ax = axes((-100.0, 275.0, 70.0), (100.0, 425.0, 170.0))
    assert [len(a) for a in ax] == [5, 4, 3]
    assert all(np.allclose(np.diff(a), 50.0) for a in ax)


@pytest.mark.parametrize("at", [(-100.0, 275.0, 70.0), (13.0, 301.0, 95.0), (99.0, 424.0, 169.0), (0.0, 350.0, 120.0)])
def test_the_grid_interpolates_a_linearly_varying_j_exactly(at):
    store, _ = linear_grid()
    x, y, z = at
    want = F * (1.0 + 0.001 * (x + 0.5 * (y - 350.0) - 0.3 * (z - 120.0)))
    got = Grid(store).at(None, FakeArm(at))
    assert np.allclose(got.full, want) and np.allclose(got.J, want[:3])
    assert not Grid(store).calibrates


def test_beyond_the_grid_the_edge_matrices_are_used():
    store, ax = linear_grid()
    inside = store.interpolate((ax[0][-1], ax[1][0], ax[2][0]))
    assert np.allclose(store.interpolate((ax[0][-1] + 80.0, ax[1][0] - 50.0, ax[2][0] - 30.0)), inside)


def test_domingos_rule_holds_on_a_smooth_grid_and_is_found_broken_where_it_is():
    store, _ = linear_grid(0.0005)           # at most 2.5 % per 5 cm
    assert store.rough() == [] and store.smooth_share() == 1.0
    full = store.full.copy()
    full[2, 1, 1, 0, 0] *= 1.5               # one node's element 50 % off
    bad = JacobianGrid(store.axes, full, store.condition, 0)
    pairs = {(a, b) for a, b, _ in bad.rough()}
    assert pairs == {((1, 1, 1), (2, 1, 1)), ((2, 1, 1), (3, 1, 1)), ((2, 0, 1), (2, 1, 1)),
                     ((2, 1, 1), (2, 2, 1)), ((2, 1, 0), (2, 1, 1)), ((2, 1, 1), (2, 1, 2))}
    assert 0.0 < bad.smooth_share() < 1.0


@pytest.mark.parametrize("shape", [(5, 4, 3), (6, 5, 3), (1, 1, 1), (2, 3, 2)])
def test_the_calibration_pass_visits_every_node_once_a_spacing_at_a_time(shape):
    order = snake(shape)
    assert len(order) == len(set(order)) == int(np.prod(shape))
    assert all(sum(abs(a - b) for a, b in zip(p, q)) == 1 for p, q in zip(order, order[1:]))


@pytest.mark.parametrize("moves, n", [((2.0, 2.0, 12.0), 3), ((4.0, 2.0, 12.0), 4), ((2.0, 8.0, 24.0), 6)])
def test_calibration_moves_count_the_doublings(moves, n):
    c = Calibration(np.eye(3), np.zeros((4, 3)), np.diag(moves), np.zeros((3, 4)), 1.0)
    assert calibration_moves(c) == n


@pytest.mark.parametrize("z1, z2", [(700.0, 700.0), (670.0, 700.0), (720.0, 650.0)])
def test_the_tool_points_image_is_the_midpoints_in_perspective(z1, z2):
    """Two equal tips at depths z1, z2: their midpoint's image, from their images and apparent sizes."""
    f = 930.0
    a, b = np.array([-38.0, 5.0, z1]), np.array([38.0, -3.0, z2])
    u = lambda p: f * p[:2] / p[2]          # noqa: E731
    size = lambda p: f * 16.0 / p[2]        # noqa: E731 (a 16 mm tip)
    tips = CameraTips(tuple(u(a)), tuple(u(b)), size(a), size(b))
    assert np.allclose(tips.mid, u(0.5 * (a + b)), atol=1e-9)
    plain = 0.5 * (u(a) + u(b))
    assert (z1 == z2) == bool(np.allclose(plain, u(0.5 * (a + b))))
