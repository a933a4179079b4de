"""Vision-guided plans: somass plan --acquire reach, run by somass run (thesis §4.7, §4.8).

The thesis ran each of 6 plans twice with the parts disturbed ±30 mm / ±15°
and saw no failure (§4.7).  Here: the chair on the reach cell (the default
cell with the camera placed for reach) over seeds, the issue's done-when
(the default cell, seed 4); plan56-reach is tests/test_plan56_reach.py.
"""
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass.cli import cli

ROOT = Path(__file__).resolve().parents[1]
REACH_CELL = str(ROOT / "plans/cells/reach.toml")


@pytest.fixture(scope="module")
def chair_plans(tmp_path_factory):
    d = tmp_path_factory.mktemp("plans")
    out = {}
    for name, cell in (("default", None), ("reach", REACH_CELL)):
        path = d / f"chair-{name}.txt"
        args = ["plan", str(ROOT / "plans/shapes/chair.shape"), "--acquire", "reach", "-o", str(path)]
        if cell:
            args += ["--cell", cell]
        r = CliRunner().invoke(cli, args)
        assert r.exit_code == 0, r.output
        text = path.read_text()
        assert "CALL reach(" in text and "zpatget" not in text.split("\n", 3)[-1]
        out[name] = str(path)
    return out


@pytest.mark.parametrize("cell, seed", [("reach", 4), ("reach", 5), ("reach", 6), ("default", 4)])
def test_chair_by_reach_verifies(chair_plans, cell, seed):
    args = ["run", chair_plans[cell], "--seed", str(seed)]
    if cell == "reach":
        args += ["--cell", REACH_CELL]
    r = CliRunner().invoke(cli, args)
    assert r.exit_code == 0, r.output[-1500:]
    assert "verified: the assembly is the target figure" in r.output



def test_a_finger_gap_plan_scored_against_its_figure_keeps_its_pads(tmp_path):
    """``--shape`` scores against the figure, each part less the pads its plan's header gave it.

    The cube needs a finger gap (b5 and b7 are put 13 gaps, 26 mm, further along y); scored against
    the bare figure those two were "not in the figure" on every seed (``somass trials run ... --shape cube``).
    """
    import json

    plan = tmp_path / "cube.txt"
    r = CliRunner().invoke(cli, ["plan", str(ROOT / "plans/shapes/cube.shape"), "-o", str(plan)])
    assert r.exit_code == 0, r.output
    assert "1 finger gap" in r.output
    r = CliRunner().invoke(cli, ["run", str(plan), "--shape", "cube", "--seed", "0", "--json"])
    js = json.loads(r.stdout.strip().splitlines()[-1])
    assert js["verified"], js.get("reasons")
    assert r.exit_code == 0
