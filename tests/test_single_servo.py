"""The image-plane servo's arithmetic (thesis §4.4.2, equations 4.1-4.5), without a cell."""
import math

import numpy as np
import pytest

from somass.modules.single import servo as sv


def _true_map(yaw_cam: float, elevation: float, scale: float) -> np.ndarray:
    """A camera above the plane looking along heading *yaw_cam*: base (dx, dy) -> image (du, dv)."""
    h = math.radians(yaw_cam)
    fwd = np.array([math.cos(h), math.sin(h)])          # away from the camera
    right = np.array([math.sin(h), -math.cos(h)])       # image right
    return scale * np.vstack([right, -math.sin(math.radians(elevation)) * fwd])


@pytest.mark.parametrize("yaw_cam, elevation, hand_yaw", [(0, 30, 0), (10, 25, 5), (-15, 45, -10), (20, 35, 12)])
def test_broyden_servo_converges_in_a_few_moves(yaw_cam, elevation, hand_yaw):
    T_true = _true_map(yaw_cam, elevation, 1.6)
    span = 88.0
    ax, ay = sv.hand_axes(hand_yaw)
    tips = -(T_true @ ay) * span                      # right tip - left tip: the image of -y times the span
    down = np.array([0.0, 1.6 * math.cos(math.radians(elevation)) * 40.0])
    T = sv.first_estimate(tips, span, sv.elevation(tips, span, down, 40.0), hand_yaw)
    rng = np.random.default_rng(1)
    goal = rng.uniform(-30, 30, 2)                    # the part's offset in the plane, mm
    pos = np.zeros(2)
    moves = 0
    while np.linalg.norm(goal - pos) > 0.5 and moves < 10:
        v = T_true @ (goal - pos)
        m = np.linalg.solve(T, v)
        pos = pos + m
        T = sv.update(T, m, T_true @ m)
        moves += 1
    assert np.linalg.norm(goal - pos) <= 0.5
    assert moves <= 5


def test_first_estimate_is_close_to_the_true_map():
    T_true = _true_map(5, 30, 1.5)
    ax, ay = sv.hand_axes(0)
    tips = -(T_true @ ay) * 88.0
    down = np.array([0.0, 1.5 * math.cos(math.radians(30)) * 40.0])
    T = sv.first_estimate(tips, 88.0, sv.elevation(tips, 88.0, down, 40.0), 0.0)
    assert np.allclose(T, T_true, atol=0.1)
    assert np.linalg.det(T) < 0


def test_update_explains_the_observed_move():
    T = np.array([[1.0, 0.2], [0.1, -0.5]])
    m = np.array([3.0, -4.0])
    seen = np.array([2.0, 5.0])
    assert np.allclose(sv.update(T, m, seen) @ m, seen)
    assert sv.update(T, np.zeros(2), seen) is T


@pytest.mark.parametrize("a, b, angle", [((1, 0), (0, 1), 90.0), ((1, 0), (1, 1), 45.0), ((1, 0), (-1, 1), -45.0),
                                         ((1, 0), (-1, 0), 0.0), ((0, 1), (1, 0), 90.0), ((1, 0), (1, -0.1), -5.71)])
def test_line_angle(a, b, angle):
    assert sv.line_angle(np.array(a, float), np.array(b, float)) == pytest.approx(angle, abs=0.01)


@pytest.mark.parametrize("yaw, nominal, want", [(10, 0, 10), (100, 0, 10), (-80, 0, 10), (44, 0, 44), (46, 0, -44),
                                                (181, 180, 181), (95, 90, 95)])
def test_nearest_yaw(yaw, nominal, want):
    assert sv.nearest_yaw(yaw, nominal) == pytest.approx(want)


def test_visible_tip_offset_head_on_is_half_the_width_towards_the_camera():
    ax, ay = sv.hand_axes(0)
    o = sv.visible_tip_offset(np.array([-1.0, 0.0]), ax, ay, 20.0, 8.0)
    assert o == pytest.approx([-10.0, 0.0])


@pytest.mark.parametrize("yaw_cam, elevation", [(0, 30), (0, 12), (0, 60), (20, 35), (-15, 25)])
def test_plane_elevation_reads_the_foreshortening_of_a_hand_facing_the_camera(yaw_cam, elevation):
    """The hand turned head-on (its x along the line of sight): |T x| / |T y| is sin(elevation), §4.4.3."""
    T = _true_map(yaw_cam, elevation, 1.6)
    assert sv.plane_elevation(T, yaw_cam) == pytest.approx(elevation, abs=0.01)


def test_plane_elevation_of_a_map_that_never_saw_the_line_of_sight_is_what_it_guessed():
    """A Broyden update along the hand's y leaves T's x column alone: the reading is the guess, not the view
    (why hand-approach probes along the line of sight before it fails 'near the horizontal')."""
    T_true = _true_map(0, 30, 1.6)
    guess = T_true.copy()
    guess[:, 0] *= 0.3                                   # T₁'s x column from a misread descent
    _, ay = sv.hand_axes(0)
    T = sv.update(guess, 20.0 * ay, T_true @ (20.0 * ay))
    assert sv.plane_elevation(T, 0) < 12.0
    ax, _ = sv.hand_axes(0)
    T = sv.update(T, 20.0 * ax, T_true @ (20.0 * ax))
    assert sv.plane_elevation(T, 0) == pytest.approx(30.0, abs=0.01)
