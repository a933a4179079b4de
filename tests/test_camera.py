"""The pinhole camera and the optical sections of a cell (sim/camera.py, sim/optics.py; thesis §4.3, §4.7)."""
import math

import numpy as np
import pytest

from camera_fake import cell_spec
from sim.camera import PinholeCamera, aimed, look_at, sight
from sim.optics import OpticsError, parse
from somass.geometry import Transform

# A camera at (0, -1000, 500) looking along +y, level: image right = +x, image down = -z.
LEVEL = PinholeCamera(look_at((0.0, -1000.0, 500.0), (0.0, 0.0, 500.0)), 900.0, (512, 512))


@pytest.mark.parametrize("point, uv", [
    # u = cx + f·X/Z, v = cy + f·Y/Z with X = x, Y = -(z - 500), Z = y + 1000 (worked by hand)
    ((0.0, 0.0, 500.0), (255.5, 255.5)),
    ((100.0, 0.0, 500.0), (255.5 + 900 * 100 / 1000, 255.5)),
    ((0.0, 0.0, 400.0), (255.5, 255.5 + 900 * 100 / 1000)),
    ((-50.0, 500.0, 650.0), (255.5 - 900 * 50 / 1500, 255.5 - 900 * 150 / 1500)),
    ((30.0, -500.0, 500.0), (255.5 + 900 * 30 / 500, 255.5)),
])
def test_projection_agrees_with_a_hand_computed_pinhole(point, uv):
    got = LEVEL.project([point])[0]
    assert got == pytest.approx(uv, abs=1e-9)


def test_projection_of_a_tilted_camera_matches_K_R_t():
    cam = PinholeCamera(aimed((10.0, 400.0, 30.0), 600.0, 12.0, 35.0), 880.0, (640, 480))
    pts = np.array([[10.0, 400.0, 30.0], [40.0, 420.0, 0.0], [-80.0, 380.0, 60.0]])
    w2c = cam.pose.inverse().matrix
    pc = pts @ w2c[:3, :3].T + w2c[:3, 3]
    uvw = pc @ cam.K.T
    assert cam.project(pts) == pytest.approx(uvw[:, :2] / uvw[:, 2:], abs=1e-9)
    assert cam.project(pts[:1])[0] == pytest.approx(cam.centre, abs=1e-9)   # aimed at the target


def test_look_at_has_no_roll_and_looks_where_asked():
    pose = aimed((0.0, 300.0, 0.0), 800.0, 0.0, 30.0)
    x, y, z = pose.matrix[:3, 0], pose.matrix[:3, 1], pose.matrix[:3, 2]
    assert x[2] == pytest.approx(0.0)                     # image right is horizontal
    assert y[2] < 0                                       # image down points down
    assert z == pytest.approx(sight(0.0, 30.0))
    assert pose.position == pytest.approx((-800 * math.cos(math.radians(30)), 300.0, 400.0))


def test_points_behind_the_camera_are_not_projected():
    uv = LEVEL.project([(0.0, -1500.0, 500.0), (0.0, 0.0, 500.0)])
    assert np.isnan(uv[0]).all() and np.isfinite(uv[1]).all()


def test_a_window_camera_sees_the_same_points_shifted():
    cam = PinholeCamera(aimed((0.0, 300.0, 0.0), 700.0, 20.0, 40.0), 900.0, (512, 512))
    win = cam.window(100, 60, 128, 96)
    pts = np.array([[0.0, 300.0, 0.0], [25.0, 310.0, 30.0]])
    assert win.project(pts) == pytest.approx(cam.project(pts) - [100, 60], abs=1e-9)
    assert win.size == (128, 96)


@pytest.mark.parametrize("uv", [(255.5, 255.5), (10.0, 400.0), (500.0, 300.0)])
def test_on_table_inverts_the_projection(uv):
    cam = PinholeCamera(aimed((0.0, 300.0, 0.0), 700.0, 20.0, 40.0), 900.0, (512, 512))
    p = cam.on_table(*uv)
    assert p[2] == pytest.approx(0.0, abs=1e-9)
    assert cam.project([p])[0] == pytest.approx(uv, abs=1e-6)


def test_the_default_cell_parses_to_the_thesis_ranges():
    o = parse(cell_spec())
    assert o.camera.distance == (500.0, 1500.0) and o.camera.pitch == (25.0, 50.0)
    assert o.camera.yaw == (-15.0, 15.0) and o.camera.focal == (850.0, 950.0)
    assert o.camera.rtx.accuracy == (2.0, 4.0) and o.camera.rtx.large == 10.0
    assert o.stereo.geometry.baseline == 180.0 and o.stereo.geometry.verge == 380.0
    assert o.lamp.position[2] > 0


def test_an_empty_cell_gets_the_defaults():
    o = parse({})
    assert o.camera.size == (512, 512) and o.camera.period == 0.04


def _with(section, key, value):
    spec = cell_spec()
    tab = spec
    for part in section.split("."):
        tab = tab.setdefault(part, {})
    tab[key] = value
    return spec


@pytest.mark.parametrize("section, key, value, field", [
    ("camera", "focal", "wide", "camera.focal"),
    ("camera", "focal", [950.0, 850.0], "camera.focal"),
    ("camera", "pitch", [25.0], "camera.pitch"),
    ("camera", "size", [512.5, 512], "camera.size"),
    ("camera", "period", -1.0, "camera.period"),
    ("camera", "lens", 16, "camera.lens"),
    ("camera.rtx", "accuracy", [2.0, "4"], "camera.rtx.accuracy"),
    ("camera.rtx", "large", 1.0, "camera.rtx.large"),
    ("camera.sensor", "noise", True, "camera.sensor.noise"),
    ("lamp", "position", [0.0, 0.0, -10.0], "lamp.position"),
    ("lamp", "ambient", 2.0, "lamp.ambient"),
    ("overview", "size", [0, 10], "overview.size"),
    ("stereo", "verge", "far", "stereo.verge"),
])
def test_a_bad_optical_field_is_named(section, key, value, field):
    with pytest.raises(OpticsError) as e:
        parse(_with(section, key, value))
    assert e.value.field == field
    assert f": error: field {field}: " in str(e.value)   # the one wording of every cell error


def test_a_section_that_is_not_a_table_is_named():
    with pytest.raises(OpticsError, match=r": error: field lamp: expected a table"):
        parse({"lamp": 3})


def test_a_transform_pose_round_trips():
    pose = Transform.xyz_rz(1.0, 2.0, 3.0, 40.0) @ Transform.rx(-120.0)
    cam = PinholeCamera(pose, 500.0, (64, 48))
    assert cam.position == pytest.approx((1.0, 2.0, 3.0))
    assert cam.depth([cam.position + 50.0 * cam.forward])[0] == pytest.approx(50.0)


def test_the_renderers_fast_projection_is_the_same_pinhole():
    cam = PinholeCamera(aimed((10.0, 400.0, 30.0), 600.0, 12.0, 35.0), 880.0, (640, 480))
    rng = np.random.default_rng(0)
    pts = rng.uniform(-300.0, 300.0, (200, 3)) + (10.0, 400.0, 30.0)
    pts = np.vstack([pts, cam.position - 100.0 * cam.forward])          # one behind the camera
    a, b = cam.project(pts), cam.project_fast(pts)
    assert np.array_equal(np.isnan(a), np.isnan(b)) and np.isnan(b[-1]).all()
    assert np.allclose(a[:-1], b[:-1], atol=1e-9)


@pytest.mark.parametrize("window", [(0, 0, 512, 512), (100, 60, 128, 96), (500, 500, 12, 12)])
def test_a_window_camera_is_the_camera_made_afresh(window):
    """The window shares its parent's world-to-camera transform: the same bits as one built from the pose."""
    cam = PinholeCamera(aimed((0.0, 300.0, 0.0), 700.0, 20.0, 40.0), 900.0, (512, 512))
    x, y, w, h = window
    win, fresh = cam.window(*window), PinholeCamera(cam.pose, cam.focal, (w, h), (cam.centre[0] - x, cam.centre[1] - y))
    assert (win.size, win.centre, win.focal) == (fresh.size, fresh.centre, fresh.focal)
    for name in ("_rvec", "_tvec", "_w2c"):
        assert np.array_equal(getattr(win, name), getattr(fresh, name))
    pts = np.array([[0.0, 300.0, 0.0], [25.0, 310.0, 30.0], [-40.0, 250.0, 5.0]])
    assert np.array_equal(win.project_fast(pts), fresh.project_fast(pts))


@pytest.mark.parametrize("size", [(0, 10), (10, 0), (-5, 5)])
def test_an_empty_window_camera_is_refused(size):
    with pytest.raises(ValueError, match="positive size"):
        LEVEL.window(0, 0, *size)
