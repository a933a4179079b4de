"""Conkie's triangles (thesis §5.3.1, figure 5-2): the cards drawn right, their tips found, the servo, its failures.

* **Occlusion** (``sim/plate.py``): where the hand's card, the table's card,
  the hand's black stem and fingers and a wooden block overlap in depth, the
  frame must show what a ray through each pixel meets first.  The reference
  knows nothing of the renderer: slabs for the boxes, Möller–Trumbore for the
  cards; the table's card is drawn green here so the two cards can be told
  apart in the picture.
* **The tips** in both cameras on the rendered cell, and where the two cards'
  tips nearly touch (one blob, a bow tie), against the truth's projection.
* **The servo** on a fake cell whose motors move a drawn card by an exactly
  linear map (no simulator): it converges, halving the height each
  iteration; and from seeded starts on the rendered cell (seeds from 0-999).
* **The named failures**: a tip not seen, J ill-conditioned, the hand's
  motors stuck (no convergence), the error stopping short, the hand's tip
  below the table's.
* **The experiment**'s JSON line at small n.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from sim.plate import Plate, _coverage
from sim.render import Renderer
from sim.triangles import HAND_DROP, HEIGHT, Triangles, build_triangles, trial
from somass.context import Context
from somass.devices import Cell
from somass.geometry import Transform
from somass.modules.single.views import white
from somass.modules.stereo.design import WHITE_LEVEL, WOOD_REDNESS
from somass.modules.stereo.triangle_seeing import tips
from somass.modules.stereo.triangle_views import TrianglePair, TriangleServo
from somass.modules.stereo.views import Calibration
from somass.registry import ModuleFailure
from sim.solid import Solid

from .fakes import FakeArm, FakeClock, FakeGripper

CELL = "plans/cells/stereo-triangles.toml"
STRIDE = 2          #: pixels between the reference's rays


# --- occlusion against a ray-cast reference ---------------------------------------------------------------------

def _rays(cam):
    w, h = cam.size
    us, vs = np.meshgrid(np.arange(0, w, STRIDE, dtype=float), np.arange(0, h, STRIDE, dtype=float))
    cx, cy = cam.centre
    d = np.stack([(us - cx) / cam.focal, (vs - cy) / cam.focal, np.ones_like(us)], -1).reshape(-1, 3)
    return np.asarray(cam.pose.matrix[:3, 3]), d @ cam.pose.matrix[:3, :3].T, us.shape


def reference(cam, scene) -> np.ndarray:
    """What the nearest thing along each sampled pixel's ray is ('' where none: the cloth): a card's owner, or
    a box's material."""
    o, d, shape = _rays(cam)
    best = np.full(len(d), np.inf)
    mat = np.full(len(d), "", dtype=object)
    for s in scene:
        if isinstance(s, Plate):                       # Möller–Trumbore, a fan of triangles
            v = s.points
            t = np.full(len(d), np.inf)
            for k in range(1, len(v) - 1):
                e1, e2 = v[k] - v[0], v[k + 1] - v[0]
                pv = np.cross(d, e2)
                det = pv @ e1
                with np.errstate(divide="ignore", invalid="ignore"):
                    inv = 1.0 / det
                    tv = o - v[0]
                    u = (pv @ tv) * inv
                    qv = np.cross(tv, e1)
                    w = (d @ qv) * inv
                    tt = (qv @ e2) * inv
                ok = (np.abs(det) > 1e-12) & (u >= 0) & (w >= 0) & (u + w <= 1) & (tt > 0)
                t = np.where(ok & (tt < t), tt, t)
        else:                                          # slabs
            m = s.pose.matrix
            rot, c = m[:3, :3], m[:3, 3]
            ol, dl = (o - c) @ rot, d @ rot
            half = np.asarray(s.size) / 2.0
            with np.errstate(divide="ignore", invalid="ignore"):
                t1, t2 = (-half - ol) / dl, (half - ol) / dl
            tn = np.nanmax(np.minimum(t1, t2), axis=1)
            tf = np.nanmin(np.maximum(t1, t2), axis=1)
            t = np.where((tn <= tf) & (tf > 0), tn, np.inf)
        hit = t < best
        best[hit] = t[hit]
        mat[hit] = s.owner if isinstance(s, Plate) else s.material
    return mat.reshape(shape)


def occlusion_scene(seed: int, dy: float, dz: float, block: float | None):
    """The triangles cell with the hand's card *dy* nearer the cameras than the table's and its tip *dz* above it,
    the table's card green, and a wooden block's centre *block* mm behind the table's card (-: in front of it)."""
    sc, tri = build_triangles(CELL, seed)
    w = sc.world
    w.hand_pose = Transform.xyz_rz(tri.x, tri.y + dy, HEIGHT + dz + HAND_DROP + HEIGHT, 90.0)
    table = Plate(tri.table_plate().vertices, "marker", "table-triangle")
    scene = [s for s in w.solids() if getattr(s, "owner", "") != "table-triangle"] + [table]
    if block is not None:
        scene.append(Solid(Transform.xyz_rz(tri.x + 15.0, tri.y - block, 20.0, 30.0), (40.0, 40.0, 40.0), "wood", "b"))
    return sc, scene


#: (the hand's card nearer the cameras by dy mm, its tip above the table's by dz mm, a block behind (+) or in front (-))
OVERLAPS = [(10.0, -30.0, None), (-10.0, -30.0, None), (20.0, -20.0, -40.0), (-12.0, -28.0, 25.0)]


@pytest.mark.parametrize("dy,dz,block", OVERLAPS)
@pytest.mark.parametrize("camera", ["left", "right"])
def test_what_is_in_front_hides_what_is_behind(dy, dz, block, camera):
    sc, scene = occlusion_scene(3, dy, dz, block)
    cam = sc.devices.cameras[camera].lens
    img = Renderer(cam.size, _lamp(), _sensor(), np.random.default_rng(0)).render(cam, scene, colour=True)
    ref = reference(cam, scene)
    sample = img[::STRIDE, ::STRIDE][: ref.shape[0], : ref.shape[1]].astype(int)
    wood = (sample[..., 2] - sample[..., 0]) > WOOD_REDNESS
    green = (sample[..., 1] - sample[..., 2]) > 30
    paint = white(sample.astype(np.uint8)) > WHITE_LEVEL
    same = np.ones(ref.shape, bool)
    for axis in (0, 1):
        for shift in (1, -1):
            same &= np.roll(ref, shift, axis=axis) == ref
    same[[0, -1], :] = same[:, [0, -1]] = False
    # round the cards only (the boxes' own outlines elsewhere are test_occlusion's)
    corners = np.concatenate([cam.project(s.points) for s in scene if isinstance(s, Plate)]) / STRIDE
    (x0, y0), (x1, y1) = np.floor(corners.min(axis=0)) - 8, np.ceil(corners.max(axis=0)) + 8
    near = np.zeros(ref.shape, bool)
    near[max(int(y0), 0):int(y1), max(int(x0), 0):int(x1)] = True
    same &= near
    want_white, want_green = (ref == "hand-triangle") & same, (ref == "table-triangle") & same
    want_dark = np.isin(ref, ["hand", "finger"]) & same
    want_wood = (ref == "wood") & same
    # (test_the_overlaps_are_real: each scene hides part of a card behind something, or something behind it)
    assert want_white.sum() + want_green.sum() > 40          # a card in sight (a block may hide the other whole)
    if want_white.any():
        assert paint[want_white].mean() > 0.98 and not green[want_white].any()
    if want_green.any():
        assert green[want_green].mean() > 0.98 and not paint[want_green].any()
    assert not (paint | green)[want_dark].any() and not wood[want_dark].any()
    if want_wood.sum():
        assert wood[want_wood].mean() > 0.98 and not (paint | green)[want_wood].any()


def _lamp():
    from sim.render import Lamp
    return Lamp()


def _sensor():
    from sim.render import Sensor
    return Sensor()


def test_the_overlaps_are_real():
    """Each configuration hides part of one card behind the other, or of a card behind a box, in some camera."""
    for dy, dz, block in OVERLAPS:
        sc, scene = occlusion_scene(3, dy, dz, block)
        hidden = 0
        for camera in ("left", "right"):
            cam = sc.devices.cameras[camera].lens
            ref = reference(cam, scene)
            for owner in ("table-triangle", "hand-triangle"):
                alone = reference(cam, [s for s in scene if getattr(s, "owner", "") == owner])
                hidden += int(((alone != "") & (ref != alone)).sum())          # a card hidden by something
                hidden += int(((alone != "") & (ref == alone) & (reference(cam, [s for s in scene if s.owner != owner])
                                                                  != "")).sum())  # or hiding something
        assert hidden > 20, (dy, dz, block)


def test_a_window_shows_the_cards_as_the_full_frame_does():
    """A window of interest (x, y, w, h) is drawn with the cards where the full frame has them."""
    sc, _ = build_triangles(CELL, 3)
    cam = sc.devices.cameras["left"].lens
    scene = sc.world.solids()
    r = Renderer(cam.size, _lamp(), _sensor(), np.random.default_rng(0))
    full = white(r.render(cam, scene, colour=True)) > WHITE_LEVEL
    win = white(r.render(cam, scene, colour=True, window=(200, 80, 120, 300), dt=0.04)) > WHITE_LEVEL
    crop = full[80:380, 200:320]
    assert crop.sum() > 1000 and (crop != win).sum() < 0.02 * crop.sum()


# --- the tips ---------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("seed", [3, 17, 240])
def test_find_triangles_stereo_finds_both_tips_in_both_cameras(seed):
    sc, tri = build_triangles(CELL, seed)
    got = Context(sc.devices).call("find-triangles-stereo")
    for k, cam in enumerate(("left", "right")):
        lens = sc.devices.cameras[cam].lens
        h = lens.project([Triangles.hand_tip(sc.world.hand_pose)])[0]
        t = lens.project([tri.table_tip()])[0]
        np.testing.assert_allclose([got.hand[k], got.hand[2 + k]], h, atol=0.5)
        np.testing.assert_allclose([got.table[k], got.table[2 + k]], t, atol=0.5)


@pytest.mark.parametrize("gap", [0.3, 1.0, 3.0])
def test_tips_that_nearly_touch_are_both_found(gap):
    """The hand's tip *gap* mm above the table's: one white blob (a bow tie) in the picture, two tips in it."""
    sc, tri = build_triangles(CELL, 5)
    pose = Transform.xyz_rz(tri.x, tri.y, HEIGHT + gap + HAND_DROP + HEIGHT, 90.0)
    scene = [Triangles.hand_plate(pose), tri.table_plate()]
    for cam_name in ("left", "right"):
        cam = sc.devices.cameras[cam_name].lens
        img = Renderer(cam.size, _lamp(), _sensor(), np.random.default_rng(1)).render(cam, scene, colour=True)
        down, up = tips(img)
        assert down and up
        np.testing.assert_allclose(down[0].xy, cam.project([Triangles.hand_tip(pose)])[0], atol=0.5)
        np.testing.assert_allclose(up[0].xy, cam.project([tri.table_tip()])[0], atol=0.5)


def test_a_fingertip_is_not_a_triangle():
    """A white rectangle's blob is not a card: its width does not narrow to a point."""
    img = np.full((120, 120, 3), 30, np.uint8)
    img[30:70, 40:75] = 240
    assert tips(img) == ([], [])


# --- the servo on a fake cell -----------------------------------------------------------------------------------

HAND0 = np.array([230.0, 260.0, 150.0, 155.0])     #: the hand's tip's image (x_L, x_R, y_L, y_R) at m = 0


class FakeCamera:
    """Cloth-dark frames with the two white cards, the hand's tip at HAND0 + F m, the table's at TABLE."""

    def __init__(self, arm, F, rows, table=True):
        self.arm, self.F, self.rows, self.table = arm, F, rows, table
        self.size = (512, 512)
        self.period = 0.04

    def grab(self, window=None, colour=False):
        p = HAND0 + self.F @ self.arm.m
        cards = [np.array([[-18.0, -40.0], [18.0, -40.0], [0.0, 0.0]]) + (p[self.rows[0]], p[self.rows[1]])]
        if self.table:
            cards.append(np.array([[-18.0, 40.0], [18.0, 40.0], [0.0, 0.0]]) + (TABLE[self.rows[0]], TABLE[self.rows[1]]))
        cover = np.zeros((512, 512), np.float32)
        for c in cards:
            cover = np.maximum(cover, _coverage(c, (512, 512)))
        g = np.rint(30.0 + 200.0 * cover).astype(np.uint8)
        return np.dstack([g, g, g])


#: pixels per motor unit (m1, m2 degrees, m3 mm): the hand's tip moves up the images as m3 grows
F = np.array([[5.0, 4.0, 0.1], [4.0, -3.0, -0.1], [0.5, -1.5, -1.0], [1.0, 0.5, -1.1]])
#: the table's tip's image: where the hand's tip is at motors (3°, -2°, -160 mm), so y_R agrees with p
TABLE = HAND0 + F @ np.array([3.0, -2.0, -160.0])


def fake_ctx(F=F, table=True):
    arm = FakeArm()
    cams = {"left": FakeCamera(arm, F, (0, 2), table), "right": FakeCamera(arm, F, (1, 3), table)}
    return Context(Cell(FakeClock(), arm, FakeGripper(), cameras=cams, name="fake")), arm


def test_align_triangles_converges_on_a_linear_map_halving_the_height():
    ctx, arm = fake_ctx()
    servo = ctx.call("align-triangles")
    np.testing.assert_allclose(servo.cal.J, F[:3], atol=0.05)
    end = HAND0 + F @ arm.m
    assert np.abs((end - TABLE)[:3]).max() < 0.5                      # the tips meet in the images
    e = servo.errors
    assert e[-1] < 0.5 and servo.iterations >= 6
    ratios = [b / a for a, b in zip(e, e[1:]) if a > 5.0]              # while the height dominates the error
    assert ratios and all(0.4 < q < 0.6 for q in ratios)              # each halving halves it
    assert servo.calibration_moves == 3


def test_a_tip_not_seen_is_named():
    ctx, _ = fake_ctx(table=False)
    with pytest.raises(ModuleFailure, match=r"find-triangles-stereo: the table's triangle \(tip up\) is not seen "
                                            r"in the left camera"):
        ctx.call("align-triangles")


def test_an_ill_conditioned_j_is_named():
    alike = np.array([[5.0, 5.0, 0.1], [4.0, 4.0, -0.1], [0.5, 0.5, -1.0], [1.0, 1.0, -1.1]])
    ctx, _ = fake_ctx(alike)
    with pytest.raises(ModuleFailure, match="calibrate-with-triangle: J is ill-conditioned"):
        ctx.call("align-triangles")


def test_stuck_horizontal_motors_do_not_converge():
    ctx, arm = fake_ctx()
    arm.stuck = (0, 1)
    with pytest.raises(ModuleFailure, match="hand-move-above-triangle: the servo did not converge"):
        ctx.call("align-triangles")


def test_a_stuck_column_stops_the_error_shrinking_short_of_the_goal():
    ctx, arm = fake_ctx()
    arm.stuck = (2,)
    with pytest.raises(ModuleFailure, match="align-triangles: the image error stopped shrinking at"):
        ctx.call("align-triangles")


def test_down_half_refuses_a_hand_tip_below_the_table_tip():
    ctx, arm = fake_ctx()
    cal = Calibration(F[:3], F, np.diag([2.0, 2.0, 12.0]), (F @ np.diag([2.0, 2.0, 12.0])).T, 2.0)
    below = TrianglePair(tuple(TABLE + F @ np.array([0.0, 0.0, -10.0])), tuple(TABLE))   # 10 mm of m3 under it
    with pytest.raises(ModuleFailure, match="hand-move-down-half-triangle: the hand's tip is below the table's"):
        ctx.call("hand-move-down-half-triangle", TriangleServo(below, cal))
    assert arm.calls == 0
    level = TrianglePair(tuple(TABLE), tuple(TABLE))
    assert ctx.call("hand-move-down-half-triangle", TriangleServo(level, cal)) == 0.0


# --- on the rendered cell ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("seed", [11, 404])
def test_align_triangles_brings_the_tips_together_from_seeded_starts(seed):
    sc, tip_error, _, _ = trial(CELL, seed)
    start = tip_error()
    servo = Context(sc.devices).call("align-triangles")
    d, h, v = tip_error()
    assert start[0] > 150.0                  # the hand started some 160 mm up
    assert d < 1.2 and 6 <= servo.iterations <= 16


def test_the_experiment_prints_its_summary_last(tmp_path):
    from click.testing import CliRunner

    from somass.cli import cli

    out = tmp_path / "t.csv"
    r = CliRunner().invoke(cli, ["experiment", "stereo-triangles", "-n", "1", "--seed", "7", "--json", "-o", str(out)])
    assert r.exit_code == 0, r.output
    last = json.loads(r.output.strip().splitlines()[-1])
    for k in ("n", "failures", "mean_position_error_mm", "sd_position_error_mm", "max_position_error_mm",
              "mean_moves", "mean_orientation_error_deg", "max_orientation_error_deg"):
        assert k in last
    assert last["n"] == 1 and last["failures"] == 0
    assert last["mean_orientation_error_deg"] is None and last["max_orientation_error_deg"] is None
    assert 0.0 < last["max_position_error_mm"] < 1.2 and last["mean_moves"] > 5
    assert out.read_text().splitlines()[0].startswith("trial,seed,error_mm")


def test_a_cell_without_a_target_is_refused_by_name():
    from click.testing import CliRunner

    from somass.cli import cli

    r = CliRunner().invoke(cli, ["experiment", "stereo-triangles", "-n", "1", "--cell", "stereo"])
    assert r.exit_code == 2
    assert "stereo.toml: error: locations.target is missing" in r.output and "Traceback" not in r.output
