"""The stack-blocks plan: handles in the checker, the plan on its cell, the experiment's JSON (thesis §7.4)."""
from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from somass.cli import cli
from somass.data import resolve
from somass.lang.cellnames import load_cell_names
from somass.lang.check import check_file

NAMES = load_cell_names(resolve("cell", "stereo"))


def check(tmp_path, text):
    p = tmp_path / "p.txt"
    p.write_text(text)
    return [d.format() for d in check_file(p, names=NAMES) if d.severity == "error"]


def test_the_bundled_plan_checks_clean_on_its_cell():
    assert check_file(resolve("plan", "stack-blocks"), names=NAMES) == []


@pytest.mark.parametrize("text, message", [
    ("CALL get_three_blocks_stereo(b1, b2, b3)\nCALL hand_move_to_place(b1)\n",
     "argument 1 of 'hand_move_to_place' (loc) must be a transformation, not a handle"),
    ("CALL pick(place)\n", "argument 1 of 'pick' (p) must be a handle (on something a module saw), not a transformation"),
    ("CALL pick(3)\n", "argument 1 of 'pick' (p) must be a handle (on something a module saw), not a real"),
])
def test_a_handle_and_a_location_are_not_interchangeable(tmp_path, text, message):
    errors = check(tmp_path, text)
    assert len(errors) == 1 and message in errors[0], errors


def test_handles_pass_where_handles_are_wanted(tmp_path):
    assert check(tmp_path, "CALL get_three_blocks_stereo(b1, b2, b3)\nCALL pick(b2)\n") == []


def test_run_picks_the_stereo_cell_from_the_index_and_verifies():
    r = CliRunner().invoke(cli, ["run", "stack-blocks", "--seed", "3"])
    assert r.exit_code == 0, r.output
    assert "verified: the assembly is the target figure (3 parts in place)" in r.output


def test_the_experiment_prints_its_summary_as_the_last_json_line(tmp_path):
    out = tmp_path / "t.csv"
    r = CliRunner().invoke(cli, ["experiment", "stereo-stack", "-n", "1", "--seed", "3", "--json", "-o", str(out)])
    s = json.loads(r.output.strip().splitlines()[-1])
    assert s["n"] == 1 and s["verified"] == 1 and s["failures"] == 0 and r.exit_code == 0
    assert s["grasps"] == 3 and s["max_position_error_mm"] < 5.0 and s["max_orientation_error_deg"] < 10.0
    assert out.read_text().count("\n") == 4


def test_the_servo_knows_no_kinematics():
    """Only the blind stacking moves use the controller's Cartesian kinematics; the servo moves motors (§5.6).

    Domingo's stored matrices (§5.7) are the one exception, and say so: the grid's nodes are reached by the
    controller's approximate kinematics (``calibrate-grid`` through ``hand-move-to-place``) and indexed by
    where the controller believes the hand is (``jacobian.Grid.at``).
    """
    from pathlib import Path
    root = Path(__file__).resolve().parents[2] / "somass" / "modules" / "stereo"
    for f in sorted(root.glob("*.py")):
        text = f.read_text()
        assert "import sim" not in text and "from sim" not in text, f
        if f.name == "jacobian.py":
            assert text.count(".here()") == 1 and ".move" not in text, f
        elif f.name != "put_on.py":
            assert ".here()" not in text and ".move_to(" not in text and ".move(" not in text, f
