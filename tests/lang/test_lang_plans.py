"""Every plan under plans/ checks clean; plan56 is figure 4-5 verbatim; plan56-reach follows §4.8."""
import re
from pathlib import Path

import pytest

from somass.data import plan_entry, resolve
from somass.lang.cellnames import load_cell_names
from somass.lang.check import check_file
from somass.lang.locate import plan_files

ROOT = Path(__file__).resolve().parents[2]
PLANS = plan_files(ROOT / "plans")


def test_there_are_plans():
    assert {"plan56.txt", "plan56-reach.txt"} <= {p.name for p in PLANS}


@pytest.mark.parametrize("path", PLANS, ids=lambda p: str(p.relative_to(ROOT)))
def test_plan_checks_clean(path):
    cell = plan_entry(path).cell        # a plan written for another cell than the default is checked on it
    names = load_cell_names(resolve("cell", cell)) if cell else None
    assert [d.format() for d in check_file(path, names=names)] == []


def test_plan56_is_figure_4_5():
    text = (ROOT / "plans" / "plan56.txt").read_text()
    lines = text.splitlines()
    assert lines[0] == "; This is plan56 of the chair assembly using the soma4 part set."
    assert lines[-1] == ".END"
    assert sum(1 for l in lines if l.startswith("CALL ")) == 35
    assert "CALL zmanip(table, RZ(-90),0,0,2,RZ(-90):RZ(0):RY(-90),0,-1,2)" in lines
    thesis = Path("/work/shared/thesis.txt")
    if thesis.exists():
        assert text in thesis.read_text()


def test_plan56_reach_replaces_every_zpatget():
    a = (ROOT / "plans" / "plan56.txt").read_text().splitlines()
    b = (ROOT / "plans" / "plan56-reach.txt").read_text().splitlines()
    assert len(a) == len(b)
    changed = [(x, y) for x, y in zip(a, b) if x != y and not (x.startswith(";") and y.startswith(";"))]
    assert len(changed) == 7
    for x, y in changed:
        part = re.match(r"CALL zpatget\((b\d\.get),", x).group(1)
        assert y == f"CALL reach({part})"
