"""The Soma cube, planned with finger gaps and built in the simulated cell (§4.1.2, §4.1.4; issues 3 and 5).

SOMASS built cubes (39 of its 50 test plans, §4.1.4).  ``somass plan`` must
plan it, the plan must pass ``somass check``, and one seeded ``somass run``
must verify it against the plan's own target (cells + planned pads).
"""
from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner

from somass.cli import cli
from somass.planner.emit import TARGET_PREFIX

ROOT = Path(__file__).resolve().parents[1]


def test_cube_plans_checks_and_verifies(tmp_path):
    r = CliRunner()
    plan = tmp_path / "cube.txt"
    # --solution 1: the cube's plan comes from unique cover 1 (image 11); this skips the other covers' search
    p = r.invoke(cli, ["plan", str(ROOT / "plans/shapes/cube.shape"), "--solution", "1", "-o", str(plan)])
    assert p.exit_code == 0, p.output
    assert "1 finger gap(s)" in p.output
    text = plan.read_text()
    header = json.loads(next(l for l in text.splitlines() if l.startswith(TARGET_PREFIX))[len(TARGET_PREFIX):])
    assert max(max(v) for v in header["pads"].values()) >= 13     # a finger gap: 13 gaps of 2 mm
    c = r.invoke(cli, ["check", str(plan)])
    assert c.exit_code == 0, c.output
    run = r.invoke(cli, ["run", str(plan), "--seed", "0", "--json"])
    assert run.exit_code == 0, run.output[-2000:]
    summary = json.loads(run.output.strip().splitlines()[-1])
    assert summary["verified"] is True
    assert all(p["in_place"] and p["position_error_mm"] < 3.0 for p in summary["parts"].values())
