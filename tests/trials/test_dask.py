"""The Dask engine gives the pool's results (a 2-worker LocalCluster), and without Dask --dask says what to install.

Dask is an optional extra, but the test extra installs it: if it is missing
here the test fails saying so (never a skip that hides the engine).
"""
from __future__ import annotations

import sys

from click.testing import CliRunner

from somass.cli import cli
from somass.trials.db import ResultsDB

SEEDS = "0:2"


def _table(path):
    with ResultsDB(path) as s:
        return {r.seed: (r.verified, r.failed_line, r.module, r.message, r.sim_time_s, r.parts,
                         {k: v for k, v in r.result.items() if k != "wall_time_s"}) for r in s.rows()}


def test_dask_local_cluster_gives_the_pools_results(tmp_path):
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        raise AssertionError("dask.distributed is not installed: pip install -e '.[test]' installs it") from None
    pool, dask = tmp_path / "pool.sqlite", tmp_path / "dask.sqlite"
    r = CliRunner().invoke(cli, ["trials", "chair", "--seeds", SEEDS, "--workers", "2", "--db", str(pool)],
                           catch_exceptions=False)
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(cli, ["trials", "chair", "--seeds", SEEDS, "--workers", "2", "--dask", "local",
                                 "--db", str(dask)], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    assert "dask local" in r.stdout
    assert _table(dask) == _table(pool)
    assert len(_table(dask)) == 2


def test_without_dask_the_option_says_how_to_install_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask", None)
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    r = CliRunner().invoke(cli, ["trials", "chair", "--dask", "local", "--db", str(tmp_path / "t.sqlite")])
    assert r.exit_code == 2
    assert "pip install 'somass[dask]'" in r.stderr
