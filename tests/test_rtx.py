"""The camera heads: the RTX's error model (§5.6) and the stereo head (§6.2, §6.4) (sim/rtx.py, sim/stereo.py, sim/head.py)."""
import math

import numpy as np
import pytest

from camera_fake import FakeWorld, cell_spec, default_world
from sim.head import Aim
from sim.rig import attach
from sim.rtx import RTXErrors, RTXHead, RTXRanges
from sim.seeds import stream
from sim.stereo import StereoGeometry, StereoHead

START = Aim.towards((-600.0, 300.0, 500.0), (0.0, 300.0, 60.0))


def rtx(seed=1, ranges=RTXRanges()):
    w = FakeWorld()
    h = RTXHead(w, START, RTXErrors.draw(stream(seed, "rtx"), ranges), stream(seed, "rtx-motion"), ranges)
    w.add_actor(h)
    return w, h


def position_error(h):
    return np.asarray(h.truth.position) - np.asarray(h.belief.position)


def heading_diff(a, b):
    return (a - b + 180.0) % 360.0 - 180.0


# --- asynchronous motions (docs/architecture.md §5) -------------------------------------------
def test_a_motion_starts_and_returns_and_wait_lets_time_pass():
    w, h = rtx()
    h.rotate(9.0, 0.0)
    assert h.moving and w.now == 0.0
    assert h.pan == pytest.approx(9.0) and h.tilt == 0.0       # the controller reports what it was told
    h.wait()
    assert not h.moving
    assert w.now == pytest.approx(9.0 / RTXRanges().rate, abs=0.01)


def test_the_camera_moves_between_frames_while_the_head_moves():
    w, h = rtx()
    a = h.truth
    h.move(0.0, 0.0, 60.0)
    w.advance(0.1)
    mid = h.truth
    h.wait()
    d = lambda x, y: np.linalg.norm(np.asarray(x.position) - np.asarray(y.position))
    assert 1.0 < d(a, mid) < d(a, h.truth)


def test_zoom_is_a_move_along_the_line_of_sight():
    w, h = rtx()
    before = np.asarray(h.belief.position)
    h.zoom(100.0)
    assert np.asarray(h.belief.position) - before == pytest.approx(100.0 * START.sight)


def test_named_locations_are_the_heads_own():
    w, h = rtx()
    h.rotate(20.0, -5.0)
    h.wait()
    h.move_to("home")
    h.wait()
    assert h.pan == pytest.approx(0.0) and h.tilt == pytest.approx(0.0)
    with pytest.raises(ValueError, match="no location 'b4.get'"):
        h.move_to("b4.get")


# --- where it lands (§5.6) --------------------------------------------------------
def test_the_accuracy_field_is_repeatable_and_of_the_drawn_size():
    w, h = rtx(3)
    e = h.errors
    assert 2.0 <= e.accuracy <= 4.0
    for p in [(0, 0, 0), (-500, 300, 400), (100, 700, 50)]:
        assert np.linalg.norm(e.field(p)) == pytest.approx(e.accuracy)
    assert np.allclose(e.field((10, 20, 30)), e.field((10, 20, 30)))


def test_a_landing_is_the_belief_plus_the_models_terms():
    w, h = rtx(2)
    h.move(30.0, -10.0, 40.0)
    h.wait()
    L = h.last_landing
    expect = L["field"] + L["rotation"] + L["repeat"] + L["sag"]
    assert position_error(h) == pytest.approx(expect, abs=1e-9)
    assert np.allclose(L["field"], h.errors.field(h.belief.position))
    assert np.linalg.norm(L["rotation"]) == pytest.approx(0.0)      # no rotation, no rotation error
    assert L["sag"][2] == pytest.approx(-0.5 * h.errors.mass / 100.0)


def _mean_error(turn_deg, seeds=range(40)):
    errs = []
    for seed in seeds:
        w, h = rtx(seed)
        h.rotate(turn_deg, 0.0)
        h.wait()
        errs.append(np.linalg.norm(position_error(h)))
    return np.array(errs)


def test_position_errors_grow_with_the_rotation():
    small, mid, large = (_mean_error(t) for t in (2.0, 45.0, 120.0))
    assert 2.0 < small.mean() < 4.5            # small rotations: the 2-4 mm accuracy (+ repeatability, sag)
    assert small.mean() + 0.5 < mid.mean() < large.mean() - 0.5
    assert 6.0 < large.mean() < 10.5           # large rotations: "as much as 10 mm"
    assert max(small.max(), mid.max(), large.max()) < 10.0 + 2.0 + 2.0   # large + repeatability + sag at worst


def test_backlash_loses_the_whole_play_on_a_reversal():
    w, h = rtx(4)
    e = h.errors
    h0 = h.truth.heading
    h.rotate(10.0, 0.0)
    h.wait()
    turned = heading_diff(h0, h.truth.heading)                  # positive pan turns right: heading decreases
    assert turned == pytest.approx(10.0 * (1 + e.scale_pan) - e.backlash_pan / 2, abs=1e-9)
    h.rotate(-10.0, 0.0)
    h.wait()
    assert h.pan == pytest.approx(0.0)                          # the controller thinks it is back
    assert heading_diff(h0, h.truth.heading) == pytest.approx(e.backlash_pan / 2, abs=1e-9)
    h.rotate(0.0, 6.0)
    h.wait()
    h.rotate(0.0, -6.0)
    h.wait()
    assert h.truth.pitch - START.pitch == pytest.approx(e.backlash_tilt / 2, abs=1e-9)


def test_the_arm_bends_under_the_cameras_inertia_while_accelerating():
    w, h = rtx(5)
    h.move(0.0, 0.0, 150.0)
    path_from, path_to = np.asarray(h._from.position), np.asarray(h._to.position)
    w.advance(0.05)
    t = 0.05 / h._duration
    s = t * t * (3 - 2 * t)
    on_path = path_from + (path_to - path_from) * s
    bend = np.asarray(h.truth.position) - on_path
    acc = (path_to - path_from) * (6 - 12 * t) / h._duration ** 2 / 1000.0        # m/s²
    grams = h.errors.mass * acc / 9.81
    assert bend == pytest.approx(-np.array([1.0, 1.0, 0.5]) * grams / 100.0, rel=0.05)
    assert np.linalg.norm(bend) > 0.05
    h.wait()
    assert np.asarray(h.truth.position) == pytest.approx(path_to)             # at rest it does not bend


def test_same_seed_same_landings_different_seeds_differ():
    def run(seed):
        w, h = rtx(seed)
        out = []
        for cmd in [(5, 2), (-30, 0), (12, -4)]:
            h.rotate(*cmd)
            h.wait()
            out.append(h.truth.position + (h.truth.heading, h.truth.pitch))
        return np.array(out)
    assert np.array_equal(run(8), run(8))
    assert not np.allclose(run(8), run(9))


# --- what a module sees of a rotation (the sign conventions of sim/head.py) -------
@pytest.mark.parametrize("pan, tilt, du, dv", [(3.0, 0.0, -1, 0), (-3.0, 0.0, 1, 0), (0.0, 3.0, 0, -1), (0.0, -3.0, 0, 1)])
def test_pan_right_moves_the_picture_left_and_tilt_down_moves_it_up(pan, tilt, du, dv):
    world = default_world()
    rig = attach(world, cell_spec(), 1)
    target = rig.placement.target
    before = rig.camera.lens.project([target])[0]
    rig.head.rotate(pan, tilt)
    rig.head.wait()
    after = rig.camera.lens.project([target])[0]
    d = after - before
    for got, sign in zip(d, (du, dv)):
        if sign:
            assert got * sign > 30.0          # ~ f · 3° = 47 px
        else:
            assert abs(got) < 12.0


# --- the stereo head (§6.2, §6.4) ----------------------------------------------------
def stereo_head(seed=1, accuracy=0.0):
    w = FakeWorld()
    g = StereoGeometry(accuracy=accuracy)
    start = Aim.towards((-330.0, 300.0, 190.0), (0.0, 300.0, 0.0))
    start = Aim(tuple(np.asarray((0.0, 300.0, 0.0)) - g.verge * start.sight), start.heading, start.pitch)
    h = StereoHead(w, start, g, stream(seed, "stereo"))
    w.add_actor(h)
    return w, h


def closest_approach(pose, point):
    m = pose.matrix
    c, z = m[:3, 3], m[:3, 2]
    t = (np.asarray(point) - c) @ z
    return np.linalg.norm(c + t * z - point), np.linalg.norm(m[:3, 3])


def test_the_stereo_cameras_sit_a_baseline_apart_and_verge_at_380_mm():
    w, h = stereo_head()
    left, right = h.eye("left"), h.eye("right")
    assert np.linalg.norm(left.matrix[:3, 3] - right.matrix[:3, 3]) == pytest.approx(180.0)
    f = h.fixation
    assert f == pytest.approx((0.0, 300.0, 0.0), abs=1e-9)
    for pose in (left, right):
        miss, _ = closest_approach(pose, f)
        assert miss < 1e-9
    # the left camera is on the left of the picture's centre line
    x_axis = h.truth.pose().matrix[:3, 0]
    assert (left.matrix[:3, 3] - right.matrix[:3, 3]) @ x_axis == pytest.approx(-180.0)


@pytest.mark.parametrize("dx, dy", [(60.0, 0.0), (-60.0, 0.0), (0.0, -80.0), (0.0, 40.0), (50.0, 50.0)])
def test_left_right_up_down_keep_the_fixation_point(dx, dy):
    w, h = stereo_head()
    f = h.fixation.copy()
    before = np.asarray(h.belief.position)
    h.move(dx, dy, 0.0)
    h.wait()
    assert h.fixation == pytest.approx(f, abs=1e-6)
    assert np.linalg.norm(np.asarray(h.truth.position) - f) == pytest.approx(380.0, abs=1e-6)
    assert np.linalg.norm(np.asarray(h.truth.position) - before) > 0.5 * math.hypot(dx, dy)


def test_in_and_out_move_along_the_line_of_sight():
    w, h = stereo_head()
    s = h.belief.sight
    before = np.asarray(h.belief.position)
    h.move(0.0, 0.0, 100.0)
    h.wait()
    assert np.asarray(h.truth.position) - before == pytest.approx(100.0 * s, abs=1e-9)


def test_the_stereo_head_is_precise():
    errs = []
    for seed in range(20):
        w, h = stereo_head(seed, accuracy=0.2)
        h.move(40.0, -30.0, 20.0)
        h.wait()
        errs.append(np.linalg.norm(position_error(h)))
    assert 0.02 < np.mean(errs) < 0.4
