"""somass check walks a plan with the world its calls assume (thesis §7.2): bundled plans clean, broken ones caught."""
import json
import tomllib
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass.cli import cli
from somass.lang.cellnames import load_cell_names
from somass.lang.check import check_text
from somass.registry import default_registry

ROOT = Path(__file__).resolve().parents[2]
PLANS = ROOT / "plans"
CELL = load_cell_names(PLANS / "cells" / "default.toml")
REG = default_registry()


def lines_of(name):
    return (PLANS / name).read_text(encoding="utf-8").splitlines()


def warnings(lines, path="broken.txt", cell=CELL):
    ds = check_text("\n".join(lines) + "\n", path, REG, cell, world=True)
    assert all(d.severity == "warning" for d in ds), [d.format() for d in ds]
    return [(d.span.line, d.message) for d in ds]


def index(lines, prefix):
    (i,) = [k for k, s in enumerate(lines) if s.startswith(prefix)]
    return i


def delete(prefix):
    def edit(lines):
        del lines[index(lines, prefix)]
    return edit


def swap(a, b):
    def edit(lines):
        i, j = index(lines, a), index(lines, b)
        lines[i], lines[j] = lines[j], lines[i]
    return edit


def insert_after(prefix, text):
    def edit(lines):
        lines.insert(index(lines, prefix) + 1, text)
    return edit


def replace(prefix, text):
    def edit(lines):
        lines[index(lines, prefix)] = text
    return edit


def cell_of(name):
    """The cell a bundled plan was written for (plans/index.toml), by its names."""
    index = tomllib.loads((PLANS / "index.toml").read_text(encoding="utf-8"))["plans"]
    return load_cell_names(PLANS / "cells" / f"{index[Path(name).stem]['cell']}.toml")


@pytest.mark.parametrize("name", sorted(p.name for p in PLANS.glob("*.txt")))
def test_every_bundled_plan_checks_clean_with_the_world(name):
    text = (PLANS / name).read_text(encoding="utf-8")
    assert [d.format() for d in check_text(text, name, REG, cell_of(name), world=True)] == []


# plan, edit, the line whose call the first warning is at (its text's start after the edit; "\x00second" for
# its second occurrence), the first warning's message, and how many warnings in all: a swap also leaves the
# call moved later after a module that broke what it assumes (the hand is full, the part is gone), and says so
BROKEN = [
    ("plan56.txt", delete("CALL zpatget(b4.get"), "CALL zget(b4.get",
     "zget assumes part-at-nominal(b4.get); nothing before line {line} establishes it", 1),
    ("plan56.txt", swap("CALL zpatget(b7.get", "CALL zget(b7.get"), "CALL zget(b7.get",
     "zget assumes part-at-nominal(b7.get); nothing before line {line} establishes it", 3),
    ("plan56.txt", delete("CALL zget(b4.get"), "CALL zput(b4.put",
     "zput assumes part-in-hand; nothing before line {line} establishes it", 1),
    ("plan56.txt", delete("CALL zput(b4.put"), "CALL zpatget(b5.get",
     "zpatget assumes hand-empty; zget (line 18) left it false and nothing after it", 1),
    ("stack-blocks.txt", delete("CALL put_on(cube)"), "CALL pick(b3)",
     "pick assumes hand-empty; pick (line 14) left it false", 1),
    ("plan56.txt", swap("CALL zmanip(table, RZ(-180):RY(-90)", "CALL zput(b5.put"), "CALL zmanip(table, RZ(-180):RY(-90)",
     "zmanip assumes part-in-hand; zput (line 26) left it false", 1),
    ("plan56.txt", replace("CALL zpcalc(centre, b4.put", "SET b4.put = SHIFT(centre, 30, -30, 60)"), "CALL zput(b4.put",
     "zput assumes gaps-around(b4.put); nothing before line {line} establishes it", 1),
    ("plan56.txt", insert_after("CALL zput(b4.put", "CALL zget(b4.get:RZ(0))"), "CALL zget(b4.get:RZ(0))\x00second",
     "zget assumes part-at-nominal(b4.get); zget (line 18) left it false", 2),
    ("plan56-reach.txt", delete("CALL reach(b5.get"), "CALL zget(b5.get",
     "zget assumes part-at-nominal(b5.get); nothing before line {line} establishes it", 1),
    ("plan56-reach.txt", swap("CALL reach(b4.get", "CALL zget(b4.get"), "CALL zget(b4.get",
     "zget assumes part-at-nominal(b4.get); nothing before line {line} establishes it", 3),
    ("chair.txt", delete("CALL zpatget(b3.get"), "CALL zget(b3.get",
     "zget assumes part-at-nominal(b3.get); nothing before line {line} establishes it", 1),
]


@pytest.mark.parametrize("plan,edit,at,message,count", BROKEN, ids=[f"{b[0]}-{i}" for i, b in enumerate(BROKEN)])
def test_a_broken_plan_is_warned_of_at_the_right_line(plan, edit, at, message, count):
    lines = lines_of(plan)
    edit(lines)
    prefix, _, nth = at.partition("\x00")
    hits = [k + 1 for k, s in enumerate(lines) if s.startswith(prefix)]
    line = hits[1] if nth else hits[0]
    ws = warnings(lines, cell=cell_of(plan))
    assert len(ws) == count, ws
    assert ws[0][0] == line and all(w[0] > line for w in ws[1:]), ws
    assert ws[0][1].startswith(message.format(line=line)), ws


def test_a_dropped_fact_is_followed_through_an_alias_and_a_loop():
    src = ["CALL sinit()", "p = b4.get:RZ(90)", "CALL zpatget(b4.get, RZ(90), -1.5,0.5, RZ(0), -1.5,0.5)",
           "CALL zget(p)", "FOR i = 1 TO 2", "CALL zget(b5.get)", "END"]
    ws = warnings(src)
    assert [w[0] for w in ws] == [6, 6], ws    # b5.get was never swept, and the hand is full after line 4
    assert "part-at-nominal(b5.get)" in ws[1][1] or "part-at-nominal(b5.get)" in ws[0][1]


def test_an_argument_the_walk_cannot_follow_is_not_checked():
    assert warnings(["CALL sinit()", "CALL zget(NULL)", ".PROGRAM x(q)"][:2]) == []


def test_without_world_check_is_unchanged():
    """The static checker alone (what somass run uses) says nothing of the world."""
    assert check_text("CALL zget(b4.get)\n", "c.txt", REG, CELL) == []


def invoke(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def test_cli_warnings_leave_exit_0_and_strict_makes_them_errors(tmp_path):
    lines = lines_of("plan56.txt")
    delete("CALL zpatget(b4.get")(lines)
    p = tmp_path / "broken.txt"
    p.write_text("\n".join(lines) + "\n")
    r = invoke("check", str(p))
    assert r.exit_code == 0, r.output
    assert r.output.startswith(f"{p}:17:6: warning: zget assumes part-at-nominal(b4.get); nothing before line 17")
    assert "0 problem(s) in all, 1 warning(s)" in r.output
    r = invoke("check", "--strict", str(p))
    assert r.exit_code == 1
    assert f"{p}:17:6: error: zget assumes" in r.output
    r = invoke("check", "--json", str(p))
    assert r.exit_code == 0
    (d,) = json.loads(r.output)["plans"][0]["diagnostics"]
    assert (d["severity"], d["line"], d["col"]) == ("warning", 17, 6)
    assert d["message"] == "zget assumes part-at-nominal(b4.get); nothing before line 17 establishes it"
    r = invoke("check", "--json", "--strict", str(p))
    assert r.exit_code == 1 and json.loads(r.output)["problems"] == 1


#: Deleting these calls from plan56 leaves a plan whose calls' stated assumptions still hold, and why.
UNSEEN = {
    "sinit": "the cell starts with the hand empty, which is all a later call assumes of it",
    "zjustz": "its new height is read by no module's precondition (the sweep and snap do not depend on it)",
    "zmanip": "the grasp's orientation is the planner's, which no fact of the vocabulary states",
}


@pytest.mark.parametrize("k", [k for k, s in enumerate(lines_of("plan56.txt")) if s.startswith("CALL")])
def test_deleting_any_one_call_of_plan56_is_caught_unless_no_stated_assumption_depends_on_it(k):
    lines = lines_of("plan56.txt")
    module = lines[k][5:].split("(")[0]
    last_zput = max(i for i, s in enumerate(lines) if s.startswith("CALL zput"))
    del lines[k]
    ds = check_text("\n".join(lines) + "\n", "d.txt", REG, CELL, world=True)
    if module == "zpcalc":      # its put location is then undefined: an error of the checker itself
        assert [d.severity for d in ds] == ["error"] and "undefined name" in ds[0].message
    elif module in UNSEEN or k == last_zput:    # the last put-down: no later call needs the hand empty
        assert ds == []
    else:
        assert ds and all(d.severity == "warning" and d.span.line >= k + 1 for d in ds), [d.format() for d in ds]
