"""The planner's reach chair verifies on a fixed sample of seeds drawn from 0-999, on both bundled cells (§4.7).

The thesis's claim for chapter 4 is that the camera makes the assembly more
robust (§4.7: 12 assemblies, no failure).  A rate is measured over many seeds
(``somass trials``, docs/trials.md); this test holds the chair to a small fixed
sample of them, so that a change that breaks vision-guided assembly on seeds
nobody tuned on shows here.  The sample is a seeded draw, made once with the
draw's seed below before any of its seeds was run, so that it is nobody's
choice of easy seeds: ``random.Random(SAMPLE_SEED).sample(range(1000), 10)``.
(The earlier draw, with 1992, was not reused: its seed 337 was diagnosed on.)

Slow: twenty whole chairs, 174 s of CPU in all when measured (``/usr/bin/time
-v pytest tests/test_reach_chair_sample.py``, 2026-12-20), over the ~60 s a
test should take.  When this file was written the reach cell verified on all
ten seeds and the default cell on nine: seed 300 failed in reach(b2), find-part
taking another object for the ell (issue 12); since d4bf688 (find-part passes
over an object lower than the part can lie) all twenty verify (21 passed in
1900 s wall on the loaded machine, 2026-12-20).
"""
import random
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass.cli import cli

ROOT = Path(__file__).resolve().parents[1]
SAMPLE_SEED = 20261220  #: the draw's seed (the day the sample was drawn)
SAMPLE = sorted(random.Random(SAMPLE_SEED).sample(range(1000), 10))
CELLS = ("reach", "default")


def test_the_sample_is_the_seeded_draw():
    assert SAMPLE == [91, 97, 231, 296, 300, 396, 548, 569, 622, 977]


@pytest.fixture(scope="module")
def reach_chairs(tmp_path_factory):
    """The planner's chair with ``--acquire reach``, planned for each cell."""
    out = {}
    for cell in CELLS:
        path = tmp_path_factory.mktemp("plans") / f"reach-chair-{cell}.txt"
        r = CliRunner().invoke(cli, ["plan", "chair", "--acquire", "reach", "--cell", cell, "-o", str(path)])
        assert r.exit_code == 0, r.output
        out[cell] = str(path)
    return out


@pytest.mark.parametrize("cell", CELLS)
@pytest.mark.parametrize("seed", SAMPLE)
def test_the_reach_chair_verifies(reach_chairs, cell, seed):
    r = CliRunner().invoke(cli, ["run", reach_chairs[cell], "--seed", str(seed), "--cell", cell, "--shape", "chair"])
    assert r.exit_code == 0, r.output[-1500:]
    assert "verified" in r.output and "not verified" not in r.output, r.output[-1500:]
