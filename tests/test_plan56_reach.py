"""plan56-reach, the thesis's plan56 with reach in place of zpatget (§4.8), verifies on the cell it names.

The thesis arranged its cell for the camera ("It was possible to arrange the
environment so that all these failure modes were avoided without
difficulty", §4.7).  plan56-reach is written for the reach cell, the default
cell with the RTX's camera placed so: its header says so, plans/index.toml
says the same, and ``somass run plan56-reach`` builds that cell without
being told.  On the default cell, where the camera stands wherever the seed
puts it, reach still fails on some views (seeds 1, 2 and 5 in ``reach(b2.get)``
when this test was written: docs/reach.md, "Plans").

The seeds below are 0-2 (the first three, not chosen by outcome: 1 and 2 are
seeds that fail on the default cell).
"""
import re

import pytest
from click.testing import CliRunner

from somass.cli import cli


def _named_cell(plan_text: str) -> str:
    m = re.search(r"^; Written for the (\w+) cell \(plans/cells/(\w+)\.toml", plan_text, re.MULTILINE)
    assert m and m.group(1) == m.group(2), "plan56-reach's header must name the cell it is for"
    return m.group(1)


def test_the_header_and_the_index_name_the_same_cell():
    from somass.data import plan_entry, resolve

    plan = resolve("plan", "plan56-reach")
    entry = plan_entry(plan)
    assert entry.shape == "chair"
    assert entry.cell == _named_cell(plan.read_text(encoding="utf-8")) == "reach"


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_plan56_reach_verifies_on_the_cell_it_names(seed):
    """``somass run plan56-reach`` with no --cell: it picks the reach cell and builds the chair."""
    r = CliRunner().invoke(cli, ["run", "plan56-reach", "--seed", str(seed)])
    first = r.output.splitlines()[0]
    assert "cell reach," in first, first
    assert r.exit_code == 0, r.output[-1500:]
    assert "verified: the assembly is the target figure (7 parts in place)" in r.output
