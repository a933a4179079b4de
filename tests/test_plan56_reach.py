"""plan56-reach, the thesis's plan56 with reach in place of zpatget (§4.8), verifies on the cell it names.

(A seeded sample of reach chairs was tried here too: 9 of 10 seeds drawn
with ``random.Random(1992).sample(range(1000), 10)`` verified on the reach
cell, and the tenth after hand-feel-edge learnt to look past ±8 mm; the
reach chair's rate on unseen seeds is still short of the 99.5 % such a test
should hold to, so it is not a test yet: docs/reach.md.)
"""
from click.testing import CliRunner

from somass.cli import cli


def test_plan56_reach_verifies_on_the_cell_it_names():
    """At seed 0, where it used to fail in hand-move-down-close (b1 seen from 79° above)."""
    from somass.data import plan_entry, resolve

    plan = resolve("plan", "plan56-reach")
    entry = plan_entry(plan)
    assert entry.cell == "default" and entry.shape == "chair"
    r = CliRunner().invoke(cli, ["run", str(plan), "--seed", "0"])
    assert r.exit_code == 0, r.output[-1500:]
    assert "verified" in r.output
