"""The visual routines on frames the simulated cell renders (§4.6, §7.3): the fingertips and the part under the hand.

The cell's camera is aimed at part b4 (a test cell: the default one with a
camera target), the hand is brought above the part, and the routines are run
as ``find-hand`` and ``find-part`` would run them: the difference of two
pictures with the fingers closed and open locates the fingertips; a window
below them holds the part.  The truth (where the tips and the part's cubes
project) comes from the simulator, which only the test may read.
"""
from pathlib import Path

import numpy as np
import pytest

# The simulator is part of this project, not an optional extra: a failure to
# import it is a failure of these tests, never a skip.
import sim.cell as sim_cell
from somass.geometry import Transform
from somass.vision.fingertips import find_fingertips
from somass.vision.marker import find_hand_marker
from somass.vision.motion import find_moving
from somass.vision.pipeline import analyse
from somass.data import default_cell

ROOT = Path(__file__).resolve().parents[2]
B4 = (260.0, 480.0, 60.0)      # b4.get in the default cell


@pytest.fixture(scope="module")
def cell_file(tmp_path_factory):
    src = (ROOT / "plans" / "cells" / "default.toml").read_text()
    assert "[camera]\n" in src and "distance = [500.0, 1500.0]" in src
    src = src.replace("[camera]\n", f"[camera]\ntarget = [{B4[0]}, {B4[1]}, 40.0]\n", 1)
    src = src.replace("distance = [500.0, 1500.0]", "distance = [550.0, 650.0]", 1)
    p = tmp_path_factory.mktemp("cells") / "aimed.toml"
    p.write_text(src)
    return p


def frames(cell_file, seed):
    c = sim_cell.build(cell_file, seed)
    arm, grip, cam = c.devices.hand, c.devices.gripper, c.devices.camera_named()
    arm.move_to(Transform.xyz_rz(B4[0], B4[1], B4[2] + 45.0, 0.0))
    arm.wait()
    grip.close()
    grip.wait()
    closed = cam.grab()
    grip.open()
    grip.wait()
    opened = cam.grab()
    lens = cam.lens
    tips = [lens.project(np.array([s.pose.position]))[0] for s in c.world.solids() if s.material == "fingertip"]
    cubes = lens.project(c.world.parts["b4"].cube_centres())
    return closed, opened, sorted(tips, key=lambda t: t[0]), cubes


@pytest.fixture(scope="module", params=[1, 2, 3])
def scene(request, cell_file):
    return frames(cell_file, request.param)


def test_fingertips_found_from_the_difference_of_two_pictures(scene):
    closed, opened, true_tips, _ = scene
    m = find_moving(closed, opened)
    assert m is not None
    blobs = sorted(m.blobs[:3], key=lambda b: b.centroid[0])
    windows = tuple((b.bbox[0] - 8, b.bbox[1] - 8, b.bbox[2] + 16, b.bbox[3] + 16) for b in (blobs[0], blobs[-1]))
    tips = find_fingertips(opened, windows)
    assert tips is not None
    for tip, truth in zip(tips, true_tips):
        # the blob is the tip box's visible, lit faces: the box centre's image is near (not on) it
        x, y, w, h = tip.bbox
        assert x - 8 <= truth[0] <= x + w + 8 and y - 8 <= truth[1] <= y + h + 8
        assert np.hypot(tip.centroid[0] - truth[0], tip.centroid[1] - truth[1]) < 12
        assert tip.mean > 90


def test_the_part_under_the_hand_is_found(scene):
    closed, opened, true_tips, cubes = scene
    x0 = int(min(t[0] for t in true_tips)) - 80
    x1 = int(max(t[0] for t in true_tips)) + 80
    y0 = int(max(t[1] for t in true_tips)) + 10
    s = analyse(opened, window=(x0, y0, x1 - x0, opened.shape[0] - y0), close=3)
    assert s.objects
    part = s.objects[0]
    bx, by, bw, bh = part.attributes.bbox
    for u, v in cubes:
        assert bx <= u <= bx + bw and by <= v <= by + bh
    assert np.hypot(*(np.asarray(part.centroid) - cubes.mean(axis=0))) < 15
    assert len(part.corner_index) >= 4


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_hand_marker_is_found_in_colour(seed):
    """At the start of a run the camera looks at the hand (the default cell): the green marker is in view."""
    c = sim_cell.build(default_cell(), seed)
    colour = c.devices.camera_named().grab(colour=True)
    lens = c.devices.camera_named().lens
    (marker,) = [lens.project(np.array([s.pose.position]))[0] for s in c.world.solids() if s.material == "marker"]
    m = find_hand_marker(colour, "green")
    assert m is not None
    assert np.hypot(m.centroid[0] - marker[0], m.centroid[1] - marker[1]) < 10
    assert find_hand_marker(colour, "red") is None
