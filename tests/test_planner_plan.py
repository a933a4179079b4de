"""``somass plan``: emitted plans check, are deterministic, and build their target (§4.1.2, figure 4-5).

The strongest test here is an *ideal executor* written in the test itself: it
reads the emitted plan's lines, applies docs/module-arguments.md's meanings
with the shared :class:`~somass.geometry.Transform` (not the planner's own
rotation code), and checks that every part ends up on the cells the
``somass-target`` header names, that every grasp it performs is possible (no
cube on the palm side, none where a finger goes), and that every regrasp
picks up a cube the part really has on the table.
"""
from __future__ import annotations

import functools
import glob
import json
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from somass.cli import cli
from somass.geometry import Transform
from somass.planner.cellfile import default_cell_path, load_planner_cell
from somass.planner.emit import TARGET_PREFIX, emit
from somass.planner.plan import REASONS, plan_figure
from somass.planner.shape import load_shape

ROOT = Path(__file__).resolve().parents[1]
SHAPES = sorted(glob.glob(str(ROOT / "plans" / "shapes" / "*.shape")))
#: Figures the default cell can build (from the planner; the executor below checks each plan).
#: The others are declined with reasons; test_declined_figures_say_why checks that.
BUILDABLE = ["bathtub", "bench", "chair", "cube", "pyramid", "sofa", "steps", "tower"]
#: With finger gaps (docs/planner.md, stage 3) every figure here plans; under --strict-clearance these
#: are declined (the cube too, after all its covers: see test_cube_cover_1_strictly_declined).
STRICTLY_DECLINED = ["bench", "steps"]
#: Figures whose plans need finger gaps, and how many (from the planner; the replay below checks each gap).
FINGER_GAPS = {"bench": 2, "cube": 1, "steps": 2}


@pytest.fixture(scope="module")
def cell():
    return load_planner_cell(default_cell_path())


@functools.lru_cache(maxsize=None)
def planned(name: str):
    """The default cell's plan of a figure, made once per test session (the cube's search takes seconds)."""
    return plan_figure(load_shape(ROOT / "plans" / "shapes" / f"{name}.shape"), load_planner_cell(default_cell_path()))


def _rot(expr: str) -> np.ndarray:
    """RZ(a):RY(b)… as an integer 3x3 matrix, via the shared Transform."""
    t = Transform.identity()
    for part in expr.split(":"):
        m = re.fullmatch(r"(RZ|RY|RX)\((-?\d+)\)", part.strip())
        assert m, part
        t = t @ {"RZ": Transform.rz, "RY": Transform.ry, "RX": Transform.rx}[m.group(1)](float(m.group(2)))
    return np.rint(t.matrix[:3, :3]).astype(int)


def _valid(state: set) -> bool:
    return all(c[2] <= 0 for c in state) and (0, 1, 0) not in state and (0, -1, 0) not in state


def _apply(m, cells, d=(0, 0, 0)):
    return {tuple(int(v) for v in m @ np.array(c) + np.array(d)) for c in cells}


def execute(text: str, cell) -> dict[str, set]:
    """The ideal executor: part id -> the cells (figure coordinates) it ends on."""
    header = json.loads(next(line for line in text.splitlines() if line.startswith(TARGET_PREFIX))[len(TARGET_PREFIX):])
    off = header["offset"]
    puts, height, held, result = {}, {}, {}, {}
    for line in text.splitlines():
        line = line.split(";")[0].strip()
        if m := re.fullmatch(r"CALL zpcalc\(centre, (b\d)\.put, (-?[\d.]+),(-?[\d.]+),(\d+)\*gap, (\d+)\*gap, drop\)", line):
            puts[m.group(1)] = (float(m.group(2)), float(m.group(3)))
        elif m := re.fullmatch(r"CALL zjustz\((b\d)\.put, (\d+)\)", line):
            height[m.group(1)] = int(m.group(2))
        elif m := re.fullmatch(r"CALL (zget|zpick)\((b\d)\.get:(RZ\(-?\d+\))\)", line):
            part = m.group(2)
            pres = cell.presentations[part]
            g = pres.grasped
            assert (g[0], g[1]) == (0, 0)
            state = _apply(_rot(m.group(3)).T, [(c[0] - g[0], c[1] - g[1], c[2] - g[2]) for c in pres.cubes])
            assert _valid(state), f"{part}: cannot grasp the presentation so"
            sides = {(1, 0, 0), (-1, 0, 0)} & state
            assert (m.group(1) == "zget") == (not sides), f"{part}: zget needs a double snap, zpick when it cannot"
            held = {"part": part, "state": state}
        elif m := re.fullmatch(r"CALL zmanip\(table, ([^,]+),(-?\d+),(-?\d+),(\d+),([^,]+),(-?\d+),(-?\d+),(\d+)\)", line):
            g1, x1, y1, z1, g2, x2, y2, z2 = m.groups()
            on_table = _apply(_rot(g1), held["state"], (int(x1), int(y1), int(z1) - 1))
            assert min(c[2] for c in on_table) == 0, "the part must rest on the regrasp table"
            pick = (int(x2), int(y2), int(z2) - 1)
            assert pick in on_table, f"{held['part']}: regrasp at {pick}, not a cube of the part on the table"
            held["state"] = _apply(_rot(g2).T, [(c[0] - pick[0], c[1] - pick[1], c[2] - pick[2]) for c in on_table])
            assert _valid(held["state"]), f"{held['part']}: the regrasp is not a possible grasp"
            assert ("RY" in g1) != ("RY" in g2), "one side grasp per regrasp (Straight or Reversed case)"
        elif m := re.fullmatch(r"CALL zput\((b\d)\.put:(RZ\(-?\d+\))\)", line):
            part = m.group(1)
            assert held["part"] == part
            x, y = puts[part]
            gx, gy, gz = x - off[0], y - off[1], height[part] - 1
            assert float(gx).is_integer() and float(gy).is_integer()
            result[part] = _apply(_rot(m.group(2)), held["state"], (int(gx), int(gy), gz))
            held = {}
    return result


@pytest.mark.parametrize("name", BUILDABLE)
@pytest.mark.parametrize("acquire", ["zpatget", "reach"])
def test_plan_checks_and_builds_its_target(name, acquire, cell, tmp_path):
    from somass.lang.check import check_text

    shape = load_shape(ROOT / "plans" / "shapes" / f"{name}.shape")
    res = planned(name)
    assert res.plan is not None, res.explain()
    text = emit(res.plan, acquire=acquire, source=f"plans/shapes/{name}.shape")
    assert check_text(text, f"{name}.txt") == []
    header = json.loads(next(l for l in text.splitlines() if l.startswith(TARGET_PREFIX))[len(TARGET_PREFIX):])
    target = {p: {tuple(c) for c in cells} for p, cells in header["cells"].items()}
    assert set().union(*target.values()) == set(shape.cells)
    assert sum(len(v) for v in target.values()) == 27
    assert execute(text, cell) == target
    assert (f"CALL reach(" in text) == (acquire == "reach") and (f"CALL zpatget(" in text) == (acquire == "zpatget")
    assert text.rstrip().endswith(".END") and "CALL sinit()" in text


@pytest.mark.parametrize("name", BUILDABLE)
def test_order_is_stable_and_grasps_clear(name, cell):
    """Replay the order: each part lowered vertically, supported, on top, fingers free or given a finger gap."""
    from somass.planner.room import room

    res = planned(name)
    assert res.plan.finger_gaps == FINGER_GAPS.get(name, 0)
    owner = {c: s.part for s in res.plan.steps for c in s.cells}
    pad = {s.part: s.pad for s in res.plan.steps}
    placed: set = set()
    top = 0
    gaps = 0
    for s in res.plan.steps:
        cells = set(s.cells)
        assert not any((x, y, z2) in placed for x, y, z in cells for z2 in range(z + 1, 10)), "passes through"
        assert any(z == 0 or (x, y, z - 1) in placed for x, y, z in cells), "unsupported"
        assert max(z for *_, z in cells) >= top
        g = s.grasp.cube
        assert g in cells and g[2] == max(z for *_, z in cells)
        for f in s.grasp.fingers:
            assert f not in cells
            if f in placed:   # a finger gap: the faces are at least cell.finger_gap apart along the finger's axis
                axis = 0 if f[0] != g[0] else 1
                sign = f[axis] - g[axis]
                assert sign * (pad[owner[f]][axis] - pad[s.part][axis]) * cell.gap >= cell.finger_gap
                gaps += 1
        placed |= cells
        top = max(top, g[2])
    assert gaps == res.plan.finger_gaps
    assert room(res.plan.steps, {s.part: s.cells for s in res.plan.steps}, pad, cell) is None


def test_chair_txt_is_the_planners_output(cell):
    text = emit(plan_figure(load_shape(ROOT / "plans/shapes/chair.shape"), cell).plan,
                source="plans/shapes/chair.shape")
    assert (ROOT / "plans" / "chair.txt").read_text() == text, "regenerate: somass plan plans/shapes/chair.shape -o plans/chair.txt"


def test_deterministic(tmp_path):
    r = CliRunner()
    outs = []
    for k in range(2):
        f = tmp_path / f"p{k}.txt"
        assert r.invoke(cli, ["plan", str(ROOT / "plans/shapes/tower.shape"), "-o", str(f)]).exit_code == 0
        outs.append(f.read_bytes())
    assert outs[0] == outs[1]


@pytest.mark.parametrize("name", STRICTLY_DECLINED)
def test_strictly_declined_figures_say_why(name, tmp_path):
    out = tmp_path / "x.txt"
    r = CliRunner().invoke(cli, ["plan", str(ROOT / "plans" / "shapes" / f"{name}.shape"), "-o", str(out),
                                 "--strict-clearance"])
    assert r.exit_code == 1
    assert "no buildable plan" in r.output and "no grasp clearance" in r.output
    assert not out.exists(), "a failed plan writes nothing"
    ok = CliRunner().invoke(cli, ["plan", str(ROOT / "plans" / "shapes" / f"{name}.shape"), "-o", str(out)])
    assert ok.exit_code == 0 and f"{FINGER_GAPS[name]} finger gap(s)" in ok.output


def test_cube_cover_1_strictly_declined(cell):
    """Without finger gaps the last part of a 3x3x3 cube can never be put: docs/planner.md."""
    res = plan_figure(load_shape(ROOT / "plans/shapes/cube.shape"), cell, solution=1, strict=True)
    assert res.plan is None and res.covers_tried == 48
    assert sum(res.tally.values()) == 48 and res.tally.get("no grasp clearance", 0) > 0
    assert set(res.tally) <= {"no stable order", "no grasp clearance"}


def test_every_figure_plans():
    names = {Path(p).stem for p in SHAPES}
    assert names == set(BUILDABLE)


def test_a_declined_figure_says_why(tmp_path):
    """A regrasp table too small to hold any part: every chair cover fails, both passes are tallied, exit 1."""
    cell = tmp_path / "tiny.toml"
    text = (ROOT / "plans/cells/default.toml").read_text()
    assert "size = [150.0, 150.0]" in text
    cell.write_text(text.replace("size = [150.0, 150.0]", "size = [10.0, 10.0]"))
    out = tmp_path / "x.txt"
    r = CliRunner().invoke(cli, ["plan", str(ROOT / "plans/shapes/chair.shape"), "--cell", str(cell), "-o", str(out)])
    assert r.exit_code == 1, r.output
    assert "no buildable plan" in r.output and "without finger gaps 260 cover(s) tried" in r.output
    assert "with finger gaps 260 cover(s) tried, rejected: 260 no regrasp" in r.output
    assert not out.exists(), "a failed plan writes nothing"


def test_solution_option(tmp_path):
    r = CliRunner()
    ok = r.invoke(cli, ["plan", str(ROOT / "plans/shapes/tower.shape"), "--solution", "3"])
    assert ok.exit_code == 0 and "unique cover 3" in ok.output
    no = r.invoke(cli, ["plan", str(ROOT / "plans/shapes/sofa.shape"), "--solution", "2"])
    assert no.exit_code == 1 and "2 cover(s) tried" in no.output and "no regrasp" in no.output
    bad = r.invoke(cli, ["plan", str(ROOT / "plans/shapes/sofa.shape"), "--solution", "99"])
    assert bad.exit_code == 2


def test_bad_cell_file_exits_2(tmp_path):
    f = tmp_path / "cell.toml"
    f.write_text('cube = 30.0\n[parts.b1]\npiece = "l1ell"\nget = [0,0,60]\ncubes = [[0,0,0],[1,0,0],[2,0,0]]\n')
    r = CliRunner().invoke(cli, ["plan", str(ROOT / "plans/shapes/chair.shape"), "--cell", str(f)])
    assert r.exit_code == 2 and "parts.b1.cubes" in r.output and "Traceback" not in r.output
