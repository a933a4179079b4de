"""Patting the finished figure (thesis §4.1.2, figure 4-3; Salmon 1989): somass plan --pat and zpat.

The planner's padding leaves each part a few gaps along +x and +y of its
unpadded place; ``zpat`` pushes the figure together level by level, and a
patted plan's target is scored against the unpadded figure.
"""
from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass.cli import cli
from somass.execution import read_target_header
from somass.planner.cellfile import load_planner_cell
from somass.planner.emit import emit
from somass.planner.pat import PatCall, pat_calls
from somass.planner.plan import plan_figure
from somass.planner.shape import load_shape

ROOT = Path(__file__).resolve().parents[1]
SHAPES = ROOT / "plans" / "shapes"
CELL = ROOT / "plans" / "cells" / "default.toml"


def _plan(name: str, pat: bool) -> str:
    res = plan_figure(load_shape(SHAPES / f"{name}.shape"), load_planner_cell(CELL))
    assert res.plan is not None
    return emit(res.plan, pat=pat)


def test_the_default_plan_is_not_patted_and_keeps_its_pads():
    text = _plan("chair", pat=False)
    header, _ = read_target_header(text)
    assert "zpat(" not in text and "pads" in header and "patted" not in header


def test_pat_comes_after_the_last_zput_and_the_target_is_unpadded():
    text = _plan("chair", pat=True)
    lines = [ln.strip() for ln in text.splitlines()]
    calls = [i for i, ln in enumerate(lines) if ln.startswith("CALL ")]
    last_put = max(i for i in calls if lines[i].startswith("CALL zput("))
    pats = [i for i in calls if lines[i].startswith("CALL zpat(")]
    assert pats and min(pats) > last_put and max(calls) == max(pats)
    header, _ = read_target_header(text)
    assert "pads" not in header and header["patted"] is True
    # The same cells as the unpatted plan's target: only the padding is gone.
    plain, _ = read_target_header(_plan("chair", pat=False))
    assert header["cells"] == plain["cells"]


def _cells(name: str) -> tuple[set, tuple]:
    header, _ = read_target_header(_plan(name, pat=False))
    return {tuple(c) for v in header["cells"].values() for c in v}, tuple(header["offset"])


CHAIR_CALLS = [
    PatCall(0, 0, -1.5, 1.5, -1.5, 1.5), PatCall(1, 0, -1.5, 1.5, -1.5, 1.5),   # the seat's bottom: the edge
    PatCall(0, 1, -1.5, 1.5, -1.5, 1.5), PatCall(1, 1, -1.5, 1.5, -1.5, 1.5),   # its top: the fingers, 3 rows
] + [c for k in (2, 3, 4) for c in (PatCall(0, k, -1.5, 1.5, 0.5, 1.5), PatCall(1, k, 0.5, 1.5, -1.5, 1.5))]


@pytest.mark.parametrize("cells,offset,want,notes", [
    # the chair: levels bottom first, x then y; the back is one row along x and three one-cube columns along y
    (None, None, CHAIR_CALLS, 0),
    # a 2 x 1 bar with a cube on its +x end: level 1 is a single cube
    ({(0, 0, 0), (1, 0, 0), (1, 0, 1)}, (0, 0, 0),
     [PatCall(0, 0, -0.5, 1.5, -0.5, 0.5), PatCall(1, 0, -0.5, 0.5, -0.5, 1.5),
      PatCall(0, 1, 0.5, 1.5, -0.5, 0.5), PatCall(1, 1, -0.5, 0.5, 0.5, 1.5)], 0),
    # level 1 overhangs level 0 along x: the edge pushes level 0 alone, the fingers level 1; nothing left out
    ({(0, 0, 0), (0, 0, 1), (1, 0, 1), (0, 1, 0), (0, 1, 1), (1, 1, 1), (0, 0, 2)}, (0, 0, 0), None, 0),
    # a level-1 row whose level 2 reaches past its face is left out, with a note
    ({(0, 0, 0), (1, 0, 0), (0, 0, 1), (0, 0, 2), (1, 0, 2)}, (0, 0, 0), None, 1),
])
def test_pat_calls(cells, offset, want, notes):
    if cells is None:
        cells, offset = _cells("chair")
    calls, got_notes = pat_calls(cells, offset)
    if want is not None:
        assert calls == want
    assert len(got_notes) == notes
    ks = [c.k for c in calls]
    assert ks == sorted(ks)   # bottom first


@pytest.fixture(scope="module")
def chair_pat(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("pat") / "cp.txt"
    r = CliRunner().invoke(cli, ["plan", str(SHAPES / "chair.shape"), "--pat", "-o", str(out)])
    assert r.exit_code == 0, r.output
    return out


def test_the_patted_plan_checks(chair_pat):
    r = CliRunner().invoke(cli, ["check", str(chair_pat)])
    assert r.exit_code == 0, r.output


@pytest.mark.parametrize("seed", [3, 11])
def test_zpat_closes_the_chairs_gaps_to_within_a_millimetre_and_nothing_topples(chair_pat, seed):
    """``somass plan chair --pat && somass run --seed N`` verifies against the unpadded chair; before patting
    the parts sit 3.3 mm on average from their unpadded places (bench_pat.py), after it within 1 mm."""
    r = CliRunner().invoke(cli, ["run", str(chair_pat), "--seed", str(seed), "--json"])
    assert r.exit_code == 0, r.output[-2000:]
    s = json.loads(r.output.strip().splitlines()[-1])
    assert s["verified"] and not s["events"]
    errors = [p["position_error_mm"] for p in s["parts"].values()]
    assert sum(errors) / len(errors) <= 1.0
    assert max(errors) <= 2.0
    assert all(p["yaw_error_deg"] <= 2.0 for p in s["parts"].values())


@pytest.mark.parametrize("args,needle", [
    (("RZ(90)", 0.5, -1.5, 1.5, -1.5, 1.5), "not a whole number of levels"),
    (("RZ(90)", -1, -1.5, 1.5, -1.5, 1.5), "not a whole number of levels"),
    (("RZ(90)", 1, 1.5, -1.5, -1.5, 1.5), "the wrong way round"),
    (("RZ(0)", 0, -1.5, 1.5, -3.0, 3.0), "more than the 160 mm edge"),
])
def test_zpat_refuses_what_it_cannot_do_by_name(tmp_path, args, needle):
    plan = tmp_path / "p.txt"
    e, *nums = args
    plan.write_text("CALL sinit()\nCALL zpat(centre, " + e + ", " + ", ".join(str(v) for v in nums) + ")\n")
    r = CliRunner().invoke(cli, ["run", str(plan), "--seed", "1"])
    assert r.exit_code == 1, r.output
    assert "zpat: " in r.output and needle in r.output
