"""Every bundled name works in every command that takes a plan, a shape or a cell (somass.data).

A name (``chair``, ``chair.shape``, ``plans/shapes/chair.shape``) means the
bundled item wherever a command takes one; a name that is neither a file nor
bundled gets a did-you-mean and exit 2.  The tests run from an empty folder
holding a decoy ``plans/`` whose default cell is broken, so a command that
looked at ``./plans`` would fail.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass import data
from somass.cli import cli
from somass.run import RunError, prepare

PLANS = sorted(data.items("plan"))
SHAPES = sorted(data.items("shape"))
CELLS = sorted(data.items("cell"))
#: Chapter 5's stereo cell and its plan go only with each other: the cell has no b1.get ... b7.get and
#: its arm is the RTX in motor coordinates; the plan needs the cell's place and view (docs/stereo.md).
STEREO = {"stack-blocks": "stereo", "stack-two-blocks": "active"}
PLANS4 = [p for p in PLANS if p not in STEREO]
#: Conkie's triangles (§5.3.1) have a cell of their own and no parts or plan: `somass experiment stereo-triangles`
CELLS4 = [c for c in CELLS if c not in STEREO.values() and c != "stereo-triangles"]


@pytest.fixture(autouse=True)
def decoy_folder(tmp_path, monkeypatch):
    """An empty working folder with a decoy plans/ that must never be read."""
    (tmp_path / "plans" / "cells").mkdir(parents=True)
    (tmp_path / "plans" / "cells" / "default.toml").write_text("this is = [not toml\n")
    (tmp_path / "plans" / "shapes").mkdir()
    (tmp_path / "plans" / "shapes" / "decoy.shape").write_text("name: decoy\n#\n")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def test_the_bundle_is_what_the_checkout_ships():
    root = Path(__file__).resolve().parents[1] / "plans"
    assert PLANS == ["chair", "plan56", "plan56-reach", "stack-blocks", "stack-two-blocks"]
    assert SHAPES == sorted(p.stem for p in (root / "shapes").glob("*.shape"))
    assert CELLS == ["active", "default", "reach", "stereo", "stereo-triangles"]
    assert data.default_cell().name == "default.toml"
    assert data.plan_entry(data.items("plan")["plan56"]) == data.PlanEntry(shape="chair", cell="default")


@pytest.mark.parametrize("kind, name, stem", [
    ("shape", "chair", "chair"), ("shape", "chair.shape", "chair"), ("shape", "plans/shapes/cube.shape", "cube"),
    ("plan", "plan56", "plan56"), ("plan", "plan56.txt", "plan56"), ("plan", "plans/plan56-reach.txt", "plan56-reach"),
    ("cell", "reach", "reach"), ("cell", "reach.toml", "reach"), ("cell", "plans/cells/reach.toml", "reach"),
])
def test_a_name_means_the_bundled_item(kind, name, stem):
    p = data.resolve(kind, name)
    assert p == data.items(kind)[stem] and p.is_absolute() and p.is_file()


def test_an_existing_file_wins_over_a_bundled_name(decoy_folder):
    (decoy_folder / "chair.shape").write_text("name: mine\n#\n")
    assert data.resolve("shape", "chair.shape") == Path("chair.shape")
    assert data.resolve("shape", "chair") == data.items("shape")["chair"]


@pytest.mark.parametrize("shape", SHAPES)
def test_solve_takes_every_bundled_shape(shape):
    r = invoke("solve", shape, "--count", "--json")
    assert r.exit_code == 0, r.output
    assert json.loads(r.output)["unique"] > 0


def test_solve_counts_the_cube_by_name():
    r = invoke("solve", "cube.shape", "--count", "--json")
    assert r.exit_code == 0 and json.loads(r.output)["unique"] == 240 and json.loads(r.output)["labelled"] == 11520


@pytest.mark.parametrize("shape", SHAPES)
def test_show_takes_every_bundled_shape(shape, decoy_folder):
    r = invoke("show", shape, "-o", "s.png")
    assert r.exit_code == 0, r.output
    assert (decoy_folder / "s.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("shape", SHAPES)
def test_plan_takes_every_bundled_shape(shape, decoy_folder):
    r = invoke("plan", f"{shape}.shape", "-o", "p.txt")
    assert r.exit_code == 0, r.output
    assert "; somass-target:" in (decoy_folder / "p.txt").read_text()


@pytest.mark.parametrize("cell", CELLS4)
def test_plan_takes_every_bundled_cell(cell, decoy_folder):
    r = invoke("plan", "chair", "--cell", cell, "--acquire", "reach")
    assert r.exit_code == 0, r.output
    assert "CALL reach(" in r.output


@pytest.mark.parametrize("plan", PLANS)
def test_check_takes_every_bundled_plan(plan):
    r = invoke("check", plan, "--json")
    assert r.exit_code == 0, r.output
    assert [p["path"] for p in json.loads(r.output)["plans"]] == [str(data.items("plan")[plan])]


def test_check_without_paths_checks_the_bundled_plans_never_the_decoy(decoy_folder):
    (decoy_folder / "plans" / "broken.txt").write_text("CALL nosuch()\n")
    r = invoke("check", "--json")
    assert r.exit_code == 0, r.output
    assert sorted(Path(p["path"]).stem for p in json.loads(r.output)["plans"]) == PLANS


@pytest.mark.parametrize("plan, cell", [("plan56", c) for c in CELLS4] + list(STEREO.items()))
def test_check_takes_every_bundled_cell(plan, cell):
    r = invoke("check", plan, "--cell", cell)
    assert r.exit_code == 0, r.output


@pytest.mark.parametrize("cell", CELLS)
def test_render_takes_every_bundled_cell(cell, decoy_folder):
    r = invoke("render", "--cell", cell, "-o", "r.png")
    assert r.exit_code == 0, r.output
    assert (decoy_folder / "r.png").stat().st_size > 1000


@pytest.mark.parametrize("cell", CELLS4)
def test_reach_accuracy_takes_every_bundled_cell(cell):
    r = invoke("experiment", "reach-accuracy", "-n", "1", "--cell", cell, "--json")
    assert r.exit_code in (0, 1), r.output
    assert json.loads(r.output.strip().splitlines()[-1])["n"] == 1


@pytest.mark.parametrize("plan, cell", [(p, c) for p in PLANS4 for c in CELLS4] + list(STEREO.items()))
def test_run_prepares_every_bundled_plan_on_every_bundled_cell(plan, cell):
    p = prepare(f"{plan}.txt", cell=cell, seed=1)
    assert p.plan_path == data.items("plan")[plan] and p.cell_path == data.items("cell")[cell]
    assert p.cell_label == cell


@pytest.mark.parametrize("shape", SHAPES)
def test_run_takes_every_bundled_shape(shape):
    p = prepare("plan56", shape=shape)
    assert p.shape_cells is not None and len(p.shape_cells) == 27


def test_a_bundled_plan_knows_its_figure_and_cell():
    p = prepare("plan56.txt")
    assert p.header is None and p.cell_path == data.default_cell() and p.cell_label == "default"
    assert p.shape_cells == prepare("plan56", shape="chair").shape_cells


def test_run_plan56_by_name_scores_the_chair_without_shape():
    r = invoke("run", "plan56.txt", "--seed", "2", "--json")
    js = json.loads(r.output.strip().splitlines()[-1])
    assert r.exit_code == 0, r.output[-1500:]
    assert js["verified"] is True and len(js["parts"]) == 7 and js["yaw_reading"] == "vplus"


@pytest.mark.parametrize("args, name, suggestion", [
    (["solve", "chiar", "--count"], "chiar", "chair"),
    (["show", "chiar.shape", "-o", "x.png"], "chiar.shape", "chair"),
    (["plan", "towr"], "towr", "tower"),
    (["plan", "chair", "--cell", "reech"], "reech", "reach"),
    (["render", "--cell", "defualt", "-o", "x.png"], "defualt", "default"),
    (["experiment", "reach-accuracy", "-n", "1", "--cell", "reach2"], "reach2", "reach"),
    (["check", "plan65"], "plan65", "plan56"),
    (["check", "plan56", "--cell", "reachh"], "reachh", "reach"),
    (["run", "plan56-rech"], "plan56-rech", "plan56-reach"),
    (["run", "plan56", "--cell", "defaul"], "defaul", "default"),
    (["run", "plan56", "--shape", "sofaa"], "sofaa", "sofa"),
    (["data", "show", "benhc"], "benhc", "bench"),
])
def test_a_name_that_is_not_bundled_gets_did_you_mean_and_exit_2(args, name, suggestion, decoy_folder):
    r = invoke(*args)
    assert r.exit_code == 2, r.output
    assert f"{name}: error:" in r.output and f"did you mean '{suggestion}'" in r.output
    assert "Traceback" not in r.output
    assert not (decoy_folder / "x.png").exists()


def test_data_lists_every_bundled_item_with_its_path():
    r = invoke("data", "--json")
    assert r.exit_code == 0, r.output
    got = json.loads(r.output)
    assert {(i["kind"], i["name"]) for i in got["items"]} == \
        {(k, n) for k in data.KINDS for n in data.items(k)}
    assert all(os.path.isfile(i["path"]) for i in got["items"])
    text = invoke("data").output
    assert all(str(p) in text for p in data.items("cell").values())


@pytest.mark.parametrize("name, kind, first_line", [
    ("chair.shape", "shape", "; The chair of plan56"), ("reach", "cell", None), ("plan56", "plan", "; This is plan56"),
])
def test_data_show_prints_one_item(name, kind, first_line):
    r = invoke("data", "show", name)
    assert r.exit_code == 0
    item, text = data.show(name)
    assert item.kind == kind and r.output == text
    if first_line:
        assert r.output.startswith(first_line)


def test_every_index_entry_names_a_bundled_plan_figure_and_cell():
    listed = [i for i in data.all_items() if i.kind == "plan"]
    assert [i.name for i in listed] == PLANS
    for item in listed:
        assert item.entry is not None and item.entry.cell in CELLS, item
        assert item.entry.shape in SHAPES or (item.name in STEREO and item.entry.cell == STEREO[item.name]), item
