"""Chapter 6's cell (plans/cells/active.toml): it builds and renders from seeds, and its starts are drawn as said.

The Adept carries the stereo head, the RTX manipulates, two blocks lie a few
centimetres apart (thesis §6.2, §6.3); in at least a third of the seeds one
camera starts with the blocks merged in its image (§6.5, figure 6-4).
"""
from __future__ import annotations

import math
from itertools import combinations

import numpy as np
import pytest

from sim.active_truth import hulls, merged, occluded_cameras, separation
from sim.cell import build
from sim.stereo_head import ActiveHead
from somass.cellfile import load_cell
from somass.context import Context
from somass.data import items
from somass.devices import Arm, Camera, CameraHead, Gripper, MotorArm
from somass.modules.stereo.seeing import wood_blobs

CELL = "plans/cells/active.toml"


def test_the_cell_is_bundled():
    assert items("cell")["active"].name == "active.toml"


@pytest.mark.parametrize("seed", [0, 1, 3, 12])
def test_the_cell_builds_and_both_cameras_see_the_blocks(seed):
    c = build(CELL, seed)
    dv = c.devices
    assert set(dv.heads) == {"adept"} and dict(dv.carriers) == {"left": "adept", "right": "adept"}
    assert dv.primary == "left" and set(dv.cameras) == {"left", "right"} and dv.edge is None
    assert isinstance(dv.hand, MotorArm) and isinstance(dv.hand, Arm) and isinstance(dv.gripper, Gripper)
    head = Context(dv).head_of()
    assert isinstance(head, CameraHead) and isinstance(head, ActiveHead)
    assert sorted(c.world.parts) == ["b1", "b2"]
    for name in ("left", "right"):
        cam = dv.cameras[name]
        assert isinstance(cam, Camera)
        img = cam.grab(colour=True)
        assert img.shape == (512, 512, 3) and img.dtype == np.uint8
        blobs = wood_blobs(img)
        # one shape where the truth says they merge, else two; every block wholly in view
        assert len(blobs) == (1 if merged(c, name) else 2)
        for p in c.world.parts.values():
            assert cam.lens.sees((p.x, p.y, p.z), margin=25)


def test_the_blocks_lie_a_few_centimetres_apart_at_any_yaw():
    """§6.3: far enough apart to grasp one without touching the other (an open finger reaches 39 mm)."""
    gaps, yaws = [], []
    for seed in range(300):
        parts = build(CELL, seed, cameras=False).world.parts
        a, b = parts["b1"], parts["b2"]
        d = math.hypot(a.x - b.x, a.y - b.y)
        assert 76.0 <= d <= 124.0 + 1e-9
        gaps.append(d - a.cube / math.sqrt(2) - b.cube / math.sqrt(2))   # between their corners, at the worst
        yaws += [a.yaw % 90.0, b.yaw % 90.0]
        assert d - a.cube / math.sqrt(2) > 39.0 + 1.0                     # a finger fits beside the grasped block
    assert min(gaps) > 15.0
    assert np.histogram(yaws, bins=4, range=(0, 90))[0].min() > 100      # every yaw, roughly evenly


def test_at_least_a_third_of_the_starts_are_occluded():
    """In seeds 0-299 at least one camera sees the two blocks merged in at least a third of the starts.

    (Measured: 178 of 300, 145 in both cameras; 142 of the 146 starts drawn with an eye on the blocks' line.)
    """
    occluded = both = drawn = drawn_merged = 0
    for seed in range(300):
        c = build(CELL, seed)
        for cam in ("left", "right"):                   # and every start has both blocks well inside both views
            for outline in hulls(c, cam).values():
                assert outline is not None
                p = outline.reshape(-1, 2)
                assert min(p.min(), 511 - p.max()) > 50.0
        cams = occluded_cameras(c)
        along = c.devices.heads["adept"].start_draw.along
        occluded += bool(cams)
        both += len(cams) == 2
        drawn += along is not None
        drawn_merged += along is not None and along in cams
    assert occluded >= 100
    assert drawn_merged >= 0.9 * drawn          # the eye put on the blocks' line does see them merged
    assert 100 <= drawn <= 200                  # about half the seeds, as [stereo.start] occluded = 0.5 says
    assert both < occluded                      # some starts have one camera clear (figure 6-4)


def test_the_start_is_a_distant_view_of_the_blocks():
    for seed in range(0, 300, 7):
        c = build(CELL, seed)
        d = c.devices.heads["adept"].start_draw
        pos = np.asarray(d.aim.position)
        dist = float(np.linalg.norm(pos - np.asarray(d.midpoint)))
        assert 540.0 <= dist <= 770.0
        assert 15.0 <= d.aim.pitch <= 40.0


def test_same_seed_same_cell_and_frames():
    a, b, other = build(CELL, 7), build(CELL, 7), build(CELL, 8)
    assert a.devices.heads["adept"].start_draw == b.devices.heads["adept"].start_draw
    assert a.devices.heads["adept"].start_draw != other.devices.heads["adept"].start_draw
    for name in ("left", "right"):
        fa, fb = a.devices.cameras[name].grab(colour=True), b.devices.cameras[name].grab(colour=True)
        assert np.array_equal(fa, fb)
        assert not np.array_equal(fa, other.devices.cameras[name].grab(colour=True))


def test_separation_is_zero_where_outlines_overlap_and_grows_apart():
    c = build(CELL, 3)
    seps = {cam: separation(c, cam) for cam in ("left", "right")}
    assert all(s > 20.0 for s in seps.values())        # seed 3 starts free: the blocks well apart
    occl = next(s for s in range(50) if len(occluded_cameras(build(CELL, s))) == 2)
    assert all(separation(build(CELL, occl), cam) < 2.3 for cam in ("left", "right"))


def test_the_software_side_of_the_cell_knows_no_head_pose():
    """The nominal cell (what somass reads) has the devices and locations, and nothing of [stereo]."""
    nom = load_cell(CELL)
    assert set(nom.places) == {"centre", "view", "b1.get", "b2.get"}
    text = repr(nom)
    for secret in ("stereo", "verge", "baseline", "start", "heading", "pitch", "occluded"):
        assert secret not in text


def test_the_hand_can_move_slowly_and_be_stopped():
    """The RTX's zed at the mating's 3 mm/s (§6.9), stopped mid-way (§6.7's hand-stop)."""
    c = build(CELL, 3)
    hand, clock = c.devices.hand, c.devices.clock
    hand.speed = 3.0
    z0 = c.world.hand_pose.position[2]
    hand.move_motors(0.0, 0.0, -30.0)
    t0 = clock.now
    while clock.now - t0 < 2.0:
        c.devices.cameras["right"].grab(window=(236, 236, 40, 40))
    hand.stop()
    z1 = c.world.hand_pose.position[2]
    assert not hand.moving
    assert abs((z0 - z1) - 3.0 * (clock.now - t0)) < 0.6        # 3 mm/s, to the repeatability
    clock.sleep(1.0)
    assert abs(c.world.hand_pose.position[2] - z1) < 1e-9       # stopped stays stopped


@pytest.mark.parametrize("a,b", list(combinations(["b1", "b2"], 2)))
def test_separation_is_symmetric(a, b):
    c = build(CELL, 5)
    for cam in ("left", "right"):
        assert separation(c, cam, a, b) == pytest.approx(separation(c, cam, b, a), abs=1e-6)
