"""The planner's reach chair verifies on a fixed sample of seeds drawn from 0-999 (thesis §4.7).

Slow: ten whole chairs, about 8 s each on an idle machine (80 s in all, over
the ~60 s a test should take; it is the smallest sample the reliability
claim is checked on).  The sample is a seeded draw, so that it is nobody's
choice of easy seeds: ``random.Random(SAMPLE_SEED).sample(range(1000), 10)``.

Only the reach cell (``plans/cells/reach.toml``, the camera placed for
reach) is sampled: on the default cell, whose RTX may stand over a part or
1.5 m from it, the chair verified on 37 of 50 unseen seeds (docs/reach.md),
short of what a fixed sample could be held to.
"""
import random
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass.cli import cli

ROOT = Path(__file__).resolve().parents[1]
SAMPLE_SEED = 1992      #: the draw's seed (the thesis's year)
SAMPLE = sorted(random.Random(SAMPLE_SEED).sample(range(1000), 10))


@pytest.fixture(scope="module")
def reach_chair(tmp_path_factory):
    path = tmp_path_factory.mktemp("plans") / "reach-chair.txt"
    r = CliRunner().invoke(cli, ["plan", str(ROOT / "plans/shapes/chair.shape"), "--acquire", "reach", "-o", str(path)])
    assert r.exit_code == 0, r.output
    return str(path)


def test_the_sample_is_the_seeded_draw():
    assert SAMPLE == [64, 329, 337, 433, 479, 637, 652, 731, 762, 828]


@pytest.mark.parametrize("seed", SAMPLE)
def test_the_reach_chair_verifies_on_the_reach_cell(reach_chair, seed):
    r = CliRunner().invoke(cli, ["run", reach_chair, "--seed", str(seed), "--cell", str(ROOT / "plans/cells/reach.toml"),
                                 "--shape", str(ROOT / "plans/shapes/chair.shape")])
    assert r.exit_code == 0, r.output[-1500:]
    assert "verified" in r.output


def test_plan56_reach_verifies_on_the_cell_it_names():
    """plan56 with reach (§4.8) on the cell plans/index.toml names for it, at seed 0 (where it used to fail in
    hand-move-down-close: b1 seen from 79° above)."""
    from somass.data import plan_entry, resolve

    plan = resolve("plan", "plan56-reach")
    entry = plan_entry(plan)
    assert entry.cell == "default" and entry.shape == "chair"
    r = CliRunner().invoke(cli, ["run", str(plan), "--seed", "0"])
    assert r.exit_code == 0, r.output[-1500:]
    assert "verified" in r.output
