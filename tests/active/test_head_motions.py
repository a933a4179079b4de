"""The stereo head's ground motions on chapter 6's cell (thesis §6.4, §7.5, appendix A).

``head-centre`` pans and tilts until the blocks are in the middle of the
view; ``head-horizontal``, ``head-vertical`` and ``head-zoom`` move the head
in small steps, re-centring after each, so it travels round (or towards) the
blocks; each fails by name when its assumption breaks.  The head's motions
can be stopped while a module watches (§6.7).  Checked against the truth
(the head's true aim, the blocks' true places), which the modules never see:
they get devices that offer nothing but the protocols.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from sim.cell import build
from sim.head import Aim
from somass.context import Context
from somass.geometry import Transform
from somass.modules.active.head_centre import Centred
from somass.modules.active.head_design import CENTRE_TOL
from somass.modules.active.head_look import Aggregate, Sight, look
from somass.modules.active.head_steps import Stepped
from somass.modules.stereo.seeing import wood_blobs
from somass.registry import ModuleFailure

from .conftest import strict_context as strict

CELL = "plans/cells/active.toml"


def cell(seed: int, away: bool = True):
    """The active cell for *seed*, the hand moved out of the head's view (only the blocks are wooden anyway)."""
    c = build(CELL, seed)
    if away:
        c.devices.hand.move_to(Transform.xyz_rz(-250.0, 250.0, 300.0, 90.0))
        c.devices.hand.wait()
    return c


def head(c):
    return c.devices.heads["adept"]


def midpoint(c) -> np.ndarray:
    return np.mean([(p.x, p.y, p.z) for p in c.world.parts.values()], axis=0)


def miss(aim: Aim, point) -> float:
    """How far (mm) the line of sight of *aim* passes from *point*."""
    p, s = np.asarray(aim.position), aim.sight
    d = np.asarray(point) - p
    return float(np.linalg.norm(d - (d @ s) * s))


@pytest.mark.parametrize("seed,pan,tilt", [(3, 6.0, -4.0), (5, -8.0, 3.0), (12, 3.0, 5.0), (20, 0.0, 0.0)])
def test_head_centre_puts_the_blocks_in_the_middle(seed, pan, tilt):
    c = cell(seed)
    h = head(c)
    h.rotate(pan, tilt)
    h.wait()
    ctx = strict(c)
    before = look(ctx).error()
    r = ctx.call("head-centre")
    assert isinstance(r, Centred)
    assert math.hypot(*r.last) <= CENTRE_TOL * 512 < math.hypot(*before) or (pan == tilt == 0.0)
    assert (r.moves >= 1) == (math.hypot(*before) > CENTRE_TOL * 512)
    assert 5.0 < r.gain < 20.0                              # learnt from its own turns: the lens is ~10.5 px/°
    # the truth: the head's line of sight now passes close to the blocks' midpoint
    assert miss(h.truth, midpoint(c)) < 15.0


def test_head_centre_fails_by_name_when_nothing_is_in_view():
    c = cell(3)
    head(c).rotate(60.0, 0.0)
    head(c).wait()
    with pytest.raises(ModuleFailure, match="^head-centre: no object in view of either camera"):
        strict(c).call("head-centre")


def _distance(c) -> float:
    return float(np.linalg.norm(np.asarray(head(c).truth.position) - midpoint(c)))


@pytest.mark.parametrize("x", [120.0, -120.0])
def test_head_horizontal_travels_round_the_blocks(x):
    c = cell(3)
    h = head(c)
    ctx = strict(c)
    ctx.call("head-centre")
    a0, d0 = h.truth, _distance(c)
    right = np.array([math.sin(math.radians(a0.heading)), -math.cos(math.radians(a0.heading)), 0.0])
    r = ctx.call("head-horizontal", x)
    assert isinstance(r, Stepped) and r.moved == pytest.approx(x) and r.steps >= 3
    p = np.asarray(h.truth.position) - np.asarray(a0.position)
    assert abs(p[2]) < 5.0                                  # horizontal: no roll, the step is level
    assert np.sign(p @ right) == np.sign(x) and abs(p @ right) > 0.8 * abs(x)
    assert abs(_distance(c) - d0) < 0.05 * d0               # round the blocks, not away from them
    turned = (h.truth.heading - a0.heading + 180.0) % 360.0 - 180.0
    # the view turned by about the arc over the distance (the elliptical path of §6.4), towards the blocks
    assert abs(abs(math.radians(turned)) * d0 / abs(x) - 1.0) < 0.35 and np.sign(turned) == np.sign(x)
    assert miss(h.truth, midpoint(c)) < 15.0


def test_head_vertical_up_tilts_down_and_down_levels_the_view():
    c = cell(3)
    h = head(c)
    ctx = strict(c)
    ctx.call("head-centre")
    p0, z0 = h.truth.pitch, h.truth.position[2]
    ctx.call("head-vertical", 80.0)
    assert h.truth.position[2] > z0 + 50.0 and h.truth.pitch > p0 + 4.0
    assert miss(h.truth, midpoint(c)) < 15.0
    ctx.call("head-vertical", -160.0)
    assert h.truth.pitch < p0 - 4.0 and miss(h.truth, midpoint(c)) < 15.0


def test_head_vertical_refuses_to_go_through_the_table():
    c = cell(3)
    with pytest.raises(ModuleFailure, match="^head-vertical: the head refuses the step after .* above the table"):
        strict(c).call("head-vertical", -900.0)


@pytest.mark.parametrize("z", [200.0, -150.0])
def test_head_zoom_moves_along_the_line_of_sight(z):
    c = cell(3)
    ctx = strict(c)
    ctx.call("head-centre")
    d0, a0 = _distance(c), look(ctx).area()
    r = ctx.call("head-zoom", z)
    assert r.moved == pytest.approx(z)
    assert _distance(c) == pytest.approx(d0 - z, abs=0.08 * abs(z))
    a1 = look(ctx).area()
    assert (a1 > 1.3 * a0) if z > 0 else (a1 < 0.85 * a0)
    assert miss(head(c).truth, midpoint(c)) < 15.0


def test_the_ground_motions_are_deterministic():
    runs = []
    for _ in range(2):
        c = cell(11)
        ctx = strict(c)
        r = ctx.call("head-horizontal", 60.0)
        runs.append((r.steps, r.centred.last, head(c).truth, c.world.now))
    assert runs[0] == runs[1]


def test_a_head_motion_stops_when_the_watching_module_says():
    """§6.7: start the motion, grab, process, until the condition, then stop; it stops within a frame of it."""
    c = cell(3)
    ctx = Context(c.devices)
    ctx.call("head-centre")
    h, clock = head(c), c.devices.clock
    a0 = look(ctx, ("right",)).area()
    want = 1.4 * a0
    h.zoom(300.0)
    frames, areas = 0, []
    while h.moving:
        areas.append(look(ctx, ("right",)).area())
        frames += 1
        if areas[-1] >= want:
            h.stop()
            break
    assert not h.moving and frames > 5
    stopped = h.truth
    clock.sleep(2.0)
    assert h.truth is stopped                                   # stopped stays stopped
    grown = look(ctx, ("right",)).area()
    assert want <= grown <= want * 1.03                         # within a frame of the condition (0.64 mm a frame)
    # the controller believes it is where it stopped (the Adept's tenths of a mm)
    assert np.linalg.norm(np.asarray(h.belief.position) - np.asarray(stopped.position)) < 1.0
    # and moves on from there
    h.zoom(-10.0)
    h.wait()
    assert np.linalg.norm(np.asarray(h.truth.position) - np.asarray(stopped.position)) == pytest.approx(10.0, abs=1.0)


def test_a_40_by_40_window_is_cheap():
    """The thesis's 40 x 40 window (§6.7, §6.9): the clock moves by a sixteenth of a frame, not a frame."""
    c = cell(3)
    cam, clock = c.devices.cameras["right"], c.devices.clock
    t0 = clock.now
    win = cam.grab(window=(236, 236, 40, 40), colour=True)
    t1 = clock.now
    cam.grab(colour=True)
    t2 = clock.now
    assert win.shape == (40, 40, 3)
    assert t1 - t0 == pytest.approx(cam.period / 16) and t2 - t1 == pytest.approx(cam.period)


def test_chapter_4s_head_move_translates_the_stereo_head_along_its_own_axes():
    """head-move (appendix A: "along x or y or z reference to head coordinate") works on any CameraHead."""
    c = cell(3)
    h = head(c)
    a0 = h.truth
    strict(c).call("head-move", 10.0, -20.0, 30.0)
    assert not h.moving
    r = a0.pose().matrix[:3, :3]
    want = np.asarray(a0.position) + r @ np.array([10.0, -20.0, 30.0])
    assert np.linalg.norm(np.asarray(h.truth.position) - want) < 1.0          # the Adept's tenths of a mm
    assert h.truth.heading == pytest.approx(a0.heading) and h.truth.pitch == pytest.approx(a0.pitch)


def test_chapter_4s_head_rotate_pans_and_tilts_the_stereo_head_in_place():
    c = cell(3)
    h = head(c)
    a0 = h.truth
    strict(c).call("head-rotate", 5.0, -3.0)
    assert not h.moving
    assert h.truth.heading == pytest.approx(a0.heading - 5.0)                 # + pan turns the view right
    assert h.truth.pitch == pytest.approx(a0.pitch - 3.0)                     # - tilt looks up
    assert np.linalg.norm(np.asarray(h.truth.position) - np.asarray(a0.position)) < 1.0
    assert h.pan == pytest.approx(5.0) and h.tilt == pytest.approx(-3.0)      # what the controller reports


def test_hand_stop_stops_the_rtx_descending_at_the_mating_speed():
    """§6.7: while hand-move-down-slowly (3 mm/s), watch 40 x 40 windows; hand-stop when told."""
    c = cell(3, away=False)
    hand, clock = c.devices.hand, c.devices.clock
    ctx = strict(c)
    hand.speed = 3.0
    z0 = c.world.hand_pose.position[2]
    hand.move(0.0, 0.0, -60.0)
    t0 = clock.now
    windows = 0
    while clock.now - t0 < 3.0:
        ctx.camera("right").grab(window=(200, 200, 40, 40))
        windows += 1
    ctx.call("hand-stop")
    z1 = c.world.hand_pose.position[2]
    assert not hand.moving and windows == pytest.approx(3.0 / (0.04 / 16), abs=2)
    assert (z0 - z1) == pytest.approx(3.0 * (clock.now - t0), abs=0.6)
    clock.sleep(1.0)
    assert c.world.hand_pose.position[2] == pytest.approx(z1, abs=1e-9)


def test_the_heads_pose_never_reaches_the_modules():
    """The seam (§3.3): through the device protocols the head offers motions, joint readings relative to
    its start (pan, tilt) and nothing of where it is; the ground motions return pixels and mm as told."""
    c = cell(3)
    ctx = strict(c)
    h = ctx.head_of()
    for secret in ("truth", "belief", "eye", "locations", "start_draw", "geometry", "fixation", "_truth"):
        with pytest.raises(AttributeError):
            getattr(h, secret)
    for secret in ("lens", "_optics", "_renderer"):
        with pytest.raises(AttributeError):
            getattr(ctx.camera("left"), secret)
    r = ctx.call("head-horizontal", 40.0)
    fields = {**vars(r), **vars(r.centred)}
    assert set(fields) == {"moved", "steps", "centred", "moves", "first", "last", "gain", "look"}
    assert r.moved == 40.0                                  # what it was told, not where it is
    assert all(v is None or set(vars(v)) == {"centroid", "area", "shapes"} for v in r.centred.look.sights.values())


class Leftmost:
    """A focus on one block: the leftmost wooden shape each camera sees (chapter 5 pairs blocks left to right)."""

    def locate(self, camera, bgr):
        blobs = wood_blobs(bgr)
        if not blobs:
            return None
        b = min(blobs, key=lambda b: b.centroid[0])
        return Sight(b.centroid, float(b.area), 1)


def test_head_centre_on_centres_the_callers_target():
    c = cell(3)
    h = head(c)
    ctx = strict(c)
    r = ctx.call("head-centre-on", Leftmost())
    assert math.hypot(*r.last) <= CENTRE_TOL * 512
    # the truth: the line of sight passes through one block, not between them
    misses = sorted(miss(h.truth, (p.x, p.y, p.z)) for p in c.world.parts.values())
    assert misses[0] < 12.0 and misses[1] > 30.0
    with pytest.raises(ModuleFailure, match="^head-centre-on: no object in view"):
        h.rotate(70.0, 0.0)
        h.wait()
        ctx.call("head-centre-on", Leftmost())


class Vanishing:
    """A focus that finds the blocks' aggregate in the first look only (the target taken away meanwhile)."""

    def __init__(self):
        self.looks = 0

    def locate(self, camera, bgr):
        self.looks += 1
        return Aggregate().locate(camera, bgr) if self.looks <= 2 else None


class Running:
    """A focus that always sees the target 60-260 px right of the middle, wherever the head turns (it never settles)."""

    def __init__(self):
        self.x = 0.0

    def locate(self, camera, bgr):
        self.x += 50.0
        return Sight((255.5 + (self.x % 200.0) + 60.0, 255.5), 1000.0, 1)


@pytest.mark.parametrize("focus,words", [
    (Vanishing, "^head-centre-on: lost the target after turning"),
    (Running, "^head-centre-on: the target did not settle in the middle of the view in 10 turns"),
])
def test_head_centre_fails_by_name(focus, words):
    c = cell(3)
    h = head(c)
    h.rotate(4.0, 2.0)
    h.wait()
    with pytest.raises(ModuleFailure, match=words):
        strict(c).call("head-centre-on", focus())
