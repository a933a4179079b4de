"""The renderer and the camera devices (sim/render.py, sim/grabber.py, sim/rig.py; thesis §4.3, §4.5, §4.6, §8.2)."""
from dataclasses import replace

import cv2
import numpy as np
import pytest

from camera_fake import FakeWorld, cell_spec, default_world, hand_solids, part_solids
from sim.camera import PinholeCamera, aimed
from sim.render import ALBEDO, Lamp, Renderer, Sensor, grey
from sim.rig import attach
from sim.solid import Solid
from somass.geometry import Transform
from somass.data import default_cell

# A view down at 45° onto a few cubes, the lamp to one side: long shadows on the cloth.
VIEW = PinholeCamera(aimed((0.0, 0.0, 0.0), 700.0, 90.0, 45.0), 900.0, (512, 512))
SIDE_LAMP = Lamp(position=(-600.0, 150.0, 1200.0))


def cubes():
    return [Solid(Transform.xyz_rz(x, y, 15.0, yaw), (30.0, 30.0, 30.0), "wood", f"p{i}")
            for i, (x, y, yaw) in enumerate([(-60, 0, 10), (40, -30, -20), (20, 60, 35), (-30, 80, 0)])]


def renderer(seed=1, lamp=SIDE_LAMP, sensor=Sensor(), size=(512, 512)):
    return Renderer(size, lamp, sensor, np.random.default_rng(seed), seed)


def smoothed_histogram(img):
    h = np.bincount(img.ravel(), minlength=256).astype(float)
    return cv2.GaussianBlur(h.reshape(1, -1), (0, 0), 1.2).ravel()


# --- §4.6: the histogram has three parts --------------------------------------
def test_the_histogram_has_the_cloth_peak_the_wood_spread_and_the_shadow_mode():
    img = renderer().render(VIEW, cubes())
    h = smoothed_histogram(img)
    cloth = int(np.argmax(h))
    half = np.nonzero(h >= h[cloth] / 2)[0]
    assert half.max() - half.min() <= 16                       # the background: the highest, narrow peak
    wood = img[img > cloth + 25]
    assert 0.02 * img.size < wood.size < 0.3 * img.size        # the part: a low, wide distribution
    assert wood.std() > 15.0
    assert np.bincount(wood).max() < 0.02 * h[cloth]
    peaks = [i for i in range(1, cloth - 10) if h[i - 1] < h[i] >= h[i + 1]]
    assert peaks, "no mode darker than the cloth"
    shadow = max(peaks, key=lambda i: h[i])                    # a mode darker than the cloth: the shadow
    assert h[shadow] > 1e-3 * img.size
    assert h[shadow:cloth].min() < 0.5 * h[shadow]             # a valley between it and the cloth


def test_without_direct_light_there_is_no_shadow_mode():
    img = renderer(lamp=replace(SIDE_LAMP, ambient=1.0, diffuse=0.0)).render(VIEW, cubes())
    h = smoothed_histogram(img)
    cloth = int(np.argmax(h))
    assert h[: cloth - 10].max() < 1e-3 * img.size


def test_shadows_are_darker_than_the_cloth_where_the_lamp_casts_them():
    lamp = Lamp(position=(-600.0, 150.0, 1200.0))
    r = renderer(lamp=lamp, sensor=replace(Sensor(), noise=0.0))
    post = Solid(Transform.xyz_rz(-60.0, 0.0, 60.0), (30.0, 30.0, 120.0), "wood", "post")
    img = r.render(VIEW, [post])
    top = post.pose.apply((0.0, 0.0, 60.0))
    tip = lamp.shadow_of(np.array([top]))[0]                    # where the top's centre falls on the table
    assert np.linalg.norm(tip[:2] - (-60.0, 0.0)) > 40          # clear of the post's footprint
    u, v = np.rint(VIEW.project([tip])[0]).astype(int)
    lit = np.rint(VIEW.project([(-60.0 - (tip[0] + 60.0), -(tip[1]), 0.0)])[0]).astype(int)   # the mirror point, lit
    assert img[v, u] < img[lit[1], lit[0]] - 8


# --- materials (§4.3, §4.5) ---------------------------------------------------
def test_fingertips_are_the_brightest_and_the_marker_is_saturated_green():
    world = default_world(hand=(0.0, 0.0, 40.0))
    cam = PinholeCamera(aimed((0.0, 0.0, 60.0), 600.0, 0.0, 35.0), 900.0, (512, 512))
    r = renderer(sensor=replace(Sensor(), noise=0.0, grain=0.0))
    g = r.render(cam, world.solids())
    c = r.render(cam, world.solids(), colour=True)
    assert g.shape == (512, 512) and c.shape == (512, 512, 3) and g.dtype == c.dtype == np.uint8
    tips = [s for s in world.solids() if s.material == "fingertip"]
    for s in tips:
        u, v = np.rint(cam.project([s.pose.apply((-9.0, 0.0, 0.0))])[0]).astype(int)   # the face toward the camera
        assert g[v, u] >= np.percentile(g, 99.5) - 1
    marker = next(s for s in world.solids() if s.material == "marker")
    u, v = np.rint(cam.project([marker.pose.apply((0.0, 0.0, 2.0))])[0]).astype(int)
    b, gg, rr = (int(x) for x in c[v, u])
    assert gg > 120 and gg > 2.5 * b and gg > 2.5 * rr
    hand = next(s for s in world.solids() if s.material == "hand")
    u, v = np.rint(cam.project([hand.pose.apply((-20.0, 0.0, 0.0))])[0]).astype(int)   # its face toward the camera
    assert g[v, u] < grey(ALBEDO["wood"]) / 3


def test_nearer_faces_hide_farther_ones():
    r = renderer(sensor=replace(Sensor(), noise=0.0, grain=0.0))
    cam = PinholeCamera(aimed((0.0, 0.0, 20.0), 600.0, 90.0, 10.0), 900.0, (256, 256))
    back = Solid(Transform.xyz_rz(0.0, 100.0, 40.0), (120.0, 10.0, 80.0), "white", "wall")
    front = Solid(Transform.xyz_rz(0.0, 0.0, 20.0), (30.0, 30.0, 40.0), "hand", "hand")
    for order in ([back, front], [front, back]):
        img = renderer(size=(256, 256), sensor=replace(Sensor(), noise=0.0)).render(cam, order)
        u, v = np.rint(cam.project([(0.0, -15.0, 20.0)])[0]).astype(int)   # the front face of the black box
        assert img[v, u] < 40, order[0].owner


# --- determinism --------------------------------------------------------------
def test_same_seed_same_bytes_frame_after_frame():
    a = [renderer(7).render(VIEW, cubes(), dt=0.04) for _ in range(1)]
    r1, r2 = renderer(7), renderer(7)
    f1 = [r1.render(VIEW, cubes(), colour=k % 2 == 1, dt=0.04) for k in range(4)]
    f2 = [r2.render(VIEW, cubes(), colour=k % 2 == 1, dt=0.04) for k in range(4)]
    assert all(np.array_equal(x, y) for x, y in zip(f1, f2))
    assert np.array_equal(a[0], f1[0])
    assert not np.array_equal(f1[0], f1[2])                     # the noise changes frame to frame


def test_different_seeds_differ():
    assert not np.array_equal(renderer(1).render(VIEW, cubes()), renderer(2).render(VIEW, cubes()))


@pytest.mark.parametrize("seed", [1, 5])
def test_the_rig_on_the_real_cell_is_deterministic(seed):
    from sim.cell import build
    frames = []
    for _ in range(2):
        c = build(default_cell(), seed)
        frames.append((c.rig.camera.grab(), c.rig.camera.grab(colour=True), c.rig.overview.grab(),
                       c.rig.left.grab(window=(10, 20, 64, 48))))
    assert all(np.array_equal(x, y) for x, y in zip(*frames))
    other = build(default_cell(), seed + 1).rig.camera.grab()
    assert not np.array_equal(frames[0][0], other)


# --- windows and time (docs/architecture.md §5) ------------------------------------------------
def test_a_window_is_the_same_picture_as_the_full_frame():
    quiet = replace(Sensor(), noise=0.0)
    r = renderer(sensor=quiet)
    full = r.render(VIEW, cubes())
    win = r.render(VIEW, cubes(), window=(150, 200, 120, 90))
    assert win.shape == (90, 120)
    diff = np.abs(win.astype(int) - full[200:290, 150:270].astype(int))
    assert diff[1:-1, 1:-1].max() <= 1          # (OpenCV anti-aliases polygons clipped at the border a little differently)
    assert np.count_nonzero(diff > 1) <= 0.01 * diff.size


@pytest.mark.parametrize("window", [(600, 0, 10, 10), (-50, -50, 20, 20), (0, 0, 0, 5)])
def test_a_window_outside_the_image_is_refused(window):
    with pytest.raises(ValueError, match="window"):
        renderer().render(VIEW, cubes(), window=window)


def test_grabbing_advances_the_clock_by_the_frame_period_and_a_window_by_its_share():
    world = default_world()
    rig = attach(world, cell_spec(), 3)
    cam = rig.camera
    assert cam.period == pytest.approx(0.04) and cam.size == (512, 512)
    t = world.now
    cam.grab()
    assert world.now - t == pytest.approx(0.04)
    t = world.now
    cam.grab(window=(0, 0, 256, 128))
    assert world.now - t == pytest.approx(0.04 * 256 * 128 / 512 ** 2)
    t = world.now
    cam.grab(window=(0, 0, 8, 8))
    assert world.now - t == pytest.approx(0.04 / 16)            # the digitiser's least cost
    t = world.now
    rig.overview.grab()
    assert world.now == t and rig.overview.period == 0.0        # the observer never moves time


def test_the_camera_sees_the_world_move():
    world = default_world(hand=(0.0, 300.0, 300.0))
    rig = attach(world, cell_spec(), 4)
    a = rig.camera.grab().astype(int)
    world.extra = [s for s in world.extra if s.owner != "hand"] + hand_solids(0.0, 330.0, 300.0)
    b = rig.camera.grab().astype(int)
    moved = np.abs(a - b) > 30
    assert moved.sum() > 200                                    # the hand moved (find-moving, §4.5)


def test_automatic_gain_follows_the_scene_with_its_time_constant():
    s = Sensor()
    r = renderer(sensor=s)
    r.render(VIEW, [])
    g0 = r.gain
    big = [Solid(Transform.xyz_rz(0.0, 0.0, 1.0), (400.0, 400.0, 2.0), "white", "sheet")]
    r.render(VIEW, big, dt=0.04)
    g1 = r.gain
    settled = renderer(sensor=s)
    settled.render(VIEW, big)
    want = settled.gain
    assert want < g0
    assert g1 - g0 == pytest.approx((want - g0) * (1 - np.exp(-0.04 / s.agc_tau)), rel=1e-6)


def test_the_rig_keeps_the_camera_pose_to_itself():
    """What a module holds (somass.devices.Camera/CameraHead) exposes no pose; the lens is sim-only."""
    from somass.devices import Camera, CameraHead
    rig = attach(default_world(), cell_spec(), 2)
    for cam in (rig.camera, rig.left, rig.right):
        assert isinstance(cam, Camera)
    for head in (rig.head, rig.stereo):
        assert isinstance(head, CameraHead)
    assert rig.camera.lens.sees(rig.placement.target)           # aimed at the hand's start


@pytest.mark.parametrize("seed", range(6))
def test_placements_are_drawn_inside_the_cells_ranges(seed):
    rig = attach(default_world(), cell_spec(), seed)
    p = rig.placement
    assert 500.0 <= p.distance <= 1500.0 and 25.0 <= p.pitch <= 50.0
    assert -15.0 <= p.heading <= 15.0 and 850.0 <= p.focal <= 950.0
    true = rig.head.truth
    d = np.linalg.norm(np.asarray(true.position) - np.asarray(p.target))
    assert abs(d - p.distance) < 12.0                           # the RTX's own error on top


@pytest.mark.parametrize("apart, faces", [(0.0, 5), (0.5, 5), (3.0, 6)])
def test_faces_pressed_against_another_box_are_not_drawn(apart, faces):
    """Two cubes of a part, one on the other: the lower top face is inside the part (within 1 mm)."""
    low = Solid(Transform.xyz_rz(0.0, 0.0, 15.0), (30.0, 30.0, 30.0), "wood", "b1")
    high = Solid(Transform.xyz_rz(0.0, 0.0, 45.0 + apart), (30.0, 30.0, 30.0), "wood", "b1")
    cam = PinholeCamera(aimed((0.0, 0.0, 30.0), 400.0, 30.0, 40.0), 900.0, (256, 256))
    r = renderer(size=(256, 256))
    r.render(cam, [low, high])
    assert r.faces_drawn == faces          # 3 + 3 visible, less the lower cube's top when it is covered


def test_a_face_pressed_against_another_box_is_hidden():
    """The fingertip's top face lies under its finger: it must not show over the finger (§4.6: tips are tracked)."""
    tip = Solid(Transform.xyz_rz(0.0, 0.0, 8.0), (20.0, 8.0, 16.0), "fingertip", "finger")
    finger = Solid(Transform.xyz_rz(0.0, 0.0, 43.0), (20.0, 8.0, 54.0), "finger", "finger")
    cam = PinholeCamera(aimed((0.0, 0.0, 20.0), 250.0, 20.0, 40.0), 900.0, (256, 256))
    img = renderer(size=(256, 256), sensor=replace(Sensor(), noise=0.0, grain=0.0)).render(cam, [tip, finger])
    for y in (-3.0, 0.0, 3.0):
        u, v = np.rint(cam.project([(-10.0, y, 17.5)])[0]).astype(int)    # on the finger, just above the tip
        assert img[v, u] < 60
    u, v = np.rint(cam.project([(-10.0, 0.0, 8.0)])[0]).astype(int)       # on the tip
    assert img[v, u] > 120


# --- the short ways give the same bits (a run with the same seed is the same run) -------------------
@pytest.mark.parametrize("channels", [1, 3])
def test_the_cloth_without_wall_is_the_general_expression_to_the_bit(channels):
    r = renderer()
    lit = np.random.default_rng(3).uniform(0.3, 1.0, (17, 17)).astype(np.float32)
    wall = np.zeros((17, 17), bool)
    fast = r._shade_cloth(lit, wall, channels).copy()
    general = r._shade_cloth(lit, wall, channels, general=True)
    assert fast.dtype == general.dtype == np.float32 and fast.shape == general.shape
    assert np.array_equal(fast, general)


def test_a_moving_camera_gets_a_new_cloth_each_pose():
    """The cloth's buffers are reused from pose to pose: the picture of the first pose is not kept by mistake."""
    r = renderer(sensor=replace(Sensor(), noise=0.0))
    a = r.render(VIEW, [], dt=0.04)
    moved = VIEW.moved(aimed((0.0, 0.0, 0.0), 650.0, 60.0, 35.0))
    b = r.render(moved, [], dt=0.04)
    fresh = renderer(sensor=replace(Sensor(), noise=0.0))
    fresh.render(VIEW, [], dt=0.04)
    assert not np.array_equal(a, b)
    assert np.array_equal(b, fresh.render(moved, [], dt=0.04))


def _pressed(r, solids, tight):
    """The faces the renderer drops as pressed, with the tight candidate bound or the bounding spheres."""
    from sim import render as R

    mats = np.array([s.pose.matrix for s in solids])
    rot, ctr = mats[:, :3, :3], mats[:, :3, 3]
    half = np.array([s.size for s in solids], dtype=float) / 2.0
    corners = np.matmul(R._SIGNS[None] * half[:, None, :], rot.transpose(0, 2, 1)) + ctr[:, None, :]
    normals = rot[:, :, R._FACE_AXIS].transpose(0, 2, 1) * R._FACE_SIGN[None, :, None]
    fc = ctr[:, None, :] + normals * half[:, R._FACE_AXIS, None]
    vi, vf = np.nonzero(np.ones((len(solids), 6), bool))
    tiny = R._TINY
    try:
        R._TINY = tiny if tight else np.inf
        r_, c_ = r._pressing_candidates(fc[vi, vf], vi, ctr, half)
    finally:
        R._TINY = tiny
    pushed = corners[vi[r_][:, None], R._FACES[vf[r_]]] + normals[vi[r_], vf[r_]][:, None, :] * R._CONTACT
    local = np.matmul(pushed - ctr[c_][:, None, :], rot[c_])
    hit = (np.abs(local) <= half[c_][:, None, :] + R._CONTACT / 2).all(axis=(1, 2))
    return len(r_), sorted(set(zip(vi[r_[hit]].tolist(), vf[r_[hit]].tolist())))


@pytest.mark.parametrize("seed", [0, 3, 11])
def test_the_tight_pressed_face_bound_drops_the_faces_the_bounding_spheres_drop(seed):
    """On the real cell, hand closed on a part and parts stacked: the same faces, fewer pairs looked at."""
    from sim.cell import build

    c = build(default_cell(), seed)
    world = c.world
    stacked = [Solid(Transform.xyz_rz(0.0, 0.0, 15.0 + 30.0 * k, 7.0 * k), (30.0, 30.0, 30.0), "wood", f"s{k}")
               for k in range(3)]
    solids = world.solids() + stacked + tips_on_cube()
    r = renderer()
    n_tight, tight = _pressed(r, solids, True)
    n_loose, loose = _pressed(r, solids, False)
    assert tight == loose and len(tight) > 20
    assert n_tight < n_loose / 2


def tips_on_cube():
    """A closed hand's fingertips pressed against a cube's sides."""
    cube = Solid(Transform.xyz_rz(200.0, 0.0, 15.0, 20.0), (30.0, 30.0, 30.0), "wood", "held")
    tips = [Solid(cube.pose @ Transform.trans(0.0, s * 19.0, 0.0), (20.0, 8.0, 16.0), "fingertip", "finger")
            for s in (-1, 1)]
    return [cube] + tips


def test_the_world_hands_the_renderer_the_same_cube_solids_while_a_part_lies_still():
    from sim.cell import build

    world = build(default_cell(), 2).world
    a, b = world.solids(), world.solids()
    wood = [i for i, s in enumerate(a) if s.material == "wood"]
    assert wood and all(a[i] is b[i] for i in wood)
    name = a[wood[0]].owner
    world.parts[name].x += 5.0
    c = world.solids()
    moved = [i for i in wood if a[i].owner == name]
    assert all(c[i] is not a[i] for i in moved) and all(c[i] is a[i] for i in wood if i not in moved)
    assert all(np.allclose(c[i].pose.matrix[:3, 3], a[i].pose.matrix[:3, 3] + (5.0, 0.0, 0.0)) for i in moved)
