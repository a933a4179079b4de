"""``stack-two-blocks`` on chapter 6's cell (thesis §6.3, §6.9, §7.5): the plan, each view's condition on the
way to a stack checked against the truth, the stack scored, determinism, the experiment's JSON, the seam."""
from __future__ import annotations

import ast
import json
from pathlib import Path

import numpy as np
from click.testing import CliRunner

from sim.active_score import stack_score, trial
from sim.active_truth import occluded_cameras
from somass.cli import cli
from somass.context import Context
from somass.data import resolve
from somass.experiments import stack_two_blocks as st
from somass.lang.cellnames import load_cell_names
from somass.lang.check import check_file
from somass.registry import Ref

CELL = "plans/cells/active.toml"
ROOT = Path(__file__).resolve().parents[2]


def test_the_bundled_plan_checks_clean_on_its_cell():
    names = load_cell_names(resolve("cell", "active"))
    assert check_file(resolve("plan", "stack-two-blocks"), names=names) == []


def test_each_view_reaches_its_condition_on_the_way_to_a_stack(strict):
    """Seed 4 starts with both cameras seeing the blocks merged."""
    t = trial(CELL, 4)
    c, w = t.cell, t.cell.world
    ctx = strict(c)
    assert occluded_cameras(c) == ("left", "right")
    ctx.call("view-separate")
    assert occluded_cameras(c) == ()
    ctx.call("view-facing")
    box = {}
    ctx.call("choose-block", Ref("b", lambda: box["b"], lambda v: box.__setitem__("b", v)))
    ctx.call("pick", box["b"])
    assert w.held in ("b1", "b2")
    ctx.call("view-closeup")
    lenses = [c.devices.cameras[n].lens for n in ("left", "right")]
    for lens in lenses:         # both blocks in view, the held one big
        for n in ("b1", "b2"):
            assert lens.sees(w.part_pose(n).position, margin=10.0)
    ctx.call("head-vertical", st.RISE)
    servo = ctx.call("align-blocks")
    held, other = w.held, next(n for n in ("b1", "b2") if n != w.held)
    turned = abs((w.part_pose(held).yaw - w.part_pose(other).yaw + 45.0) % 90.0 - 45.0)
    assert turned < 4.0 and servo.cal is not None
    ctx.call("view-gap")
    eye = c.devices.heads["adept"].eye("left").position
    top = w.part_pose(other).position[2] + w.parts[other].cube / 2.0
    assert abs(eye[2] - top) < 10.0             # the head level with the table block's top face
    ctx.call("hand-put-block-down")
    rel = t.releases()
    assert len(rel) == 1 and -0.05 < rel[0].gap < 1.0
    s = stack_score(w, c.spec.cube)
    assert s.verified and s.top == held and s.offset < 5.0 and s.yaw < 4.0


def test_a_stack_is_the_same_stack_on_the_same_seed():
    def first_steps():
        t = trial(CELL, 7)
        ctx = Context(t.devices)
        ctx.call("view-separate")
        ctx.call("view-facing")
        box = {}
        ctx.call("choose-block", Ref("b", lambda: box["b"], lambda v: box.__setitem__("b", v)))
        servo = ctx.call("pick", box["b"])
        w = t.cell.world
        return (w.now, servo.moves, tuple(w.hand_pose.position), w.held,
                tuple(np.round(c.devices.heads["adept"].truth.position, 9)) if (c := t.cell) else None)
    assert first_steps() == first_steps()


def test_run_picks_the_active_cell_from_the_index_and_verifies():
    r = CliRunner().invoke(cli, ["run", "stack-two-blocks", "--seed", "3"])
    assert r.exit_code == 0, r.output
    assert "verified: the assembly is the target figure (2 parts in place)" in r.output
    # scored from the truth: the gap just before release (the press closes what the visual stop left, §6.9)
    line = next(x for x in r.output.splitlines() if x.startswith("measured (truth): "))
    release = line.split("gap before release ")[1].split(" mm")[0]
    assert 0.0 <= float(release) < 1.0, line


def test_the_experiment_prints_its_summary_as_the_last_json_line(tmp_path):
    out = tmp_path / "t.csv"
    r = CliRunner().invoke(cli, ["experiment", "stack-two-blocks", "-n", "1", "--seed", "3", "--json", "-o", str(out)])
    lines = r.output.strip().splitlines()
    s = json.loads(lines[-1])
    assert tuple(s) == ("n", "failures", "verified", "mean_position_error_mm", "max_position_error_mm",
                        "mean_orientation_error_deg", "max_gap_mm", "mean_moves", "occluded_starts",
                        "occluded_resolved")       # exactly the keys
    assert s["n"] == 1 and s["verified"] == 1 and s["failures"] == 0 and r.exit_code == 0
    assert s["max_gap_mm"] < 1.0 and s["max_position_error_mm"] < 5.0 and s["mean_moves"] >= 1
    f = json.loads(lines[-2])["figures"]                # the table's other figures, the line before
    assert f["hz_full"] == 25.0 and f["hz_window"] == 400.0      # the grabber's 40 ms frame, a 1/16 share
    assert f["hz_window_processing"] > 0 and f["hz_full_processing"] > 0
    assert json.loads(lines[-3])["seed"] == 3
    assert out.read_text().count("\n") == 2


def test_a_bad_view_gap_choice_is_refused():
    r = CliRunner().invoke(cli, ["experiment", "stack-two-blocks", "-n", "1", "--view-gap", "sideways"])
    assert r.exit_code == 2 and "sideways" in r.output


def test_the_active_modules_know_no_head_pose():
    """The seam (docs/architecture.md §2): no active module imports sim, and none reads a pose or a lens."""
    for path in sorted((ROOT / "somass" / "modules" / "active").glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                mods = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
                assert not any(m == "sim" or m.startswith("sim.") for m in mods), path.name
            if isinstance(node, ast.Attribute):
                assert node.attr not in ("truth", "lens", "eye", "belief", "world", "part_pose"), \
                    f"{path.name} reads .{node.attr}"
