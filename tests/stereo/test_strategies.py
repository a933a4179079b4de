"""``pick-using`` with each J strategy on the stereo cell, the named failures, the knock and the lean table.

One pick each (a few seconds), seeds that were looked at while building (0-999);
the rates are measured by ``somass experiment stereo-stack`` on report seeds
(docs/stereo.md), not here.
"""
from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from sim.cell import build
from somass.cli import cli
from somass.context import Context
from somass.geometry import Transform
from somass.modules.stereo.jacobian import Broyden, Grid, JacobianGrid, Once
from somass.registry import ModuleFailure, Ref

CELL = "plans/cells/stereo.toml"


def blocks(ctx):
    box = {}
    refs = [Ref(n, lambda n=n: box[n], lambda v, n=n: box.__setitem__(n, v)) for n in ("b1", "b2", "b3")]
    ctx.call("get-three-blocks-stereo", *refs)
    return box


def grasp_error(c, block, run):
    """Run *run*, and return the tool point's horizontal distance from *block*'s centre when the fingers closed."""
    w, grip = c.world, c.devices.gripper
    closes = []
    real = grip.close

    def close():
        closes.append(np.asarray(w.hand_pose.position))
        real()
    grip.close = close
    servo = run()
    p = w.parts[block]
    return servo, float(np.hypot(closes[-1][0] - p.x, closes[-1][1] - p.y))


@pytest.mark.parametrize("strategy, seed, block", [(Once(), 5, "b2"), (Broyden(), 9, "b1")])
def test_pick_using_a_calibrating_strategy_grasps_the_block(strategy, seed, block):
    c = build(CELL, seed)
    ctx = Context(c.devices)
    box = blocks(ctx)
    servo, err = grasp_error(c, block, lambda: ctx.call("pick-using", box[block], strategy))
    assert c.world.held == block and err < 5.0
    assert servo.calibration_moves >= 3 and servo.jacobian is strategy


def test_pick_using_stored_matrices_makes_no_calibration_moves_and_grasps():
    c = build(CELL, 4)
    ctx = Context(c.devices)
    p = c.world.parts["b2"]
    # a small grid round the block (2 x 2 x 3 nodes), by the controller's kinematics as calibrate-grid does it
    lo = Transform.xyz_rz(round(p.x) - 25.0, round(p.y) - 25.0, 70.0, 90.0)
    hi = Transform.xyz_rz(round(p.x) + 25.0, round(p.y) + 25.0, 170.0, 90.0)
    got = {}
    ctx.call("calibrate-grid", lo, hi, Ref("g", lambda: got["g"], lambda v: got.__setitem__("g", v)))
    store = got["g"]
    assert isinstance(store, JacobianGrid) and store.full.shape[:3] == (2, 2, 3) and store.moves >= 12 * 4
    ctx.call("hand-move-to-place", c.locations["view"])
    box = blocks(ctx)
    servo, err = grasp_error(c, "b2", lambda: ctx.call("pick-using", box["b2"], Grid(store)))
    assert c.world.held == "b2" and err < 5.0 and servo.calibration_moves == 0


def test_pick_using_refuses_what_is_not_a_strategy():
    c = build(CELL, 3, cameras=False)
    ctx = Context(c.devices)
    from somass.modules.stereo.views import BlockHandle
    with pytest.raises(ModuleFailure, match="pick: 'broyden' is not a J strategy"):
        ctx.call("pick-using", BlockHandle(1, {"left": (1.0, 1.0), "right": (1.0, 1.0)}), "broyden")


def test_a_column_leaning_beyond_what_move_above_tolerates_is_named():
    c = build(CELL, 3, lean=30.0)
    ctx = Context(c.devices)
    box = blocks(ctx)
    with pytest.raises(ModuleFailure, match=r"pick: the hand's vertical axis leans \d+° from the vertical"):
        ctx.call("pick", box["b1"])


def test_a_knocked_camera_still_stacks_with_j_updated_on_the_run():
    r = CliRunner().invoke(cli, ["experiment", "stereo-stack", "-n", "1", "--seed", "7", "--fault", "camera-bump",
                                 "--json"])
    s = json.loads(r.output.strip().splitlines()[-1])
    assert s["fault"] == "camera-bump:2,10" and s["jacobian"] == "broyden"
    assert s["verified"] == 1 and r.exit_code == 0, r.output


def test_the_lean_series_is_one_table_with_a_row_per_lean(tmp_path):
    out = tmp_path / "lean.csv"
    r = CliRunner().invoke(cli, ["experiment", "stereo-stack", "-n", "1", "--seed", "3", "--lean", "0,12",
                                 "-o", str(out)])
    rows = [ln for ln in r.output.splitlines() if ln.strip() and ln.split()[0] in ("0", "12")]
    assert len(rows) == 2 and "within about ±10°" in r.output
    lines = out.read_text().splitlines()
    assert lines[0].startswith("lean,jacobian,trial") and {ln.split(",")[0] for ln in lines[1:]} == {"0.0", "12.0"}


@pytest.mark.parametrize("lean, says", [("x", "expected degrees or a list"), ("5,40", "must be in [0, 30]")])
def test_a_bad_lean_is_refused_by_name(lean, says):
    r = CliRunner().invoke(cli, ["experiment", "stereo-stack", "-n", "1", "--lean", lean])
    assert r.exit_code != 0 and says in r.output and "Traceback" not in r.output


def _blob(x, y):
    from somass.vision.blobs import Blob
    return Blob((float(x), float(y)), 4000, (int(x) - 30, int(y) - 30, 60, 60))


@pytest.mark.parametrize("shift", [(0.0, 0.0), (38.0, -21.0), (-33.0, 22.0)])
def test_a_block_is_found_again_after_its_camera_is_knocked(shift):
    """The blocks shift alike: the shift that puts the other blocks of the scene on blobs is the knock.

    (Up to half the blocks' spacing: a line of equally spaced blocks shifted by a whole spacing, one of them
    gone, looks the same as one shifted by none, and the nearer reading is taken.)
    """
    from somass.modules.stereo.blocks import find_again
    scene = ((100.0, 250.0), (180.0, 262.0), (262.0, 270.0))
    s = np.asarray(shift)
    blobs = [_blob(*(np.asarray(q) + s)) for q in scene[1:]]          # block 1 already picked
    got = find_again(blobs, scene[1], scene)
    assert got is blobs[0]
    assert find_again(blobs, scene[2], scene) is blobs[1]


def test_a_block_farther_than_any_knock_is_not_found():
    from somass.modules.stereo.blocks import find_again
    assert find_again([_blob(400.0, 250.0)], (100.0, 250.0), ((100.0, 250.0),)) is None
