"""somass experiment reach-accuracy --workers/--db: the same table on the trials machinery, and it resumes."""
from __future__ import annotations

from click.testing import CliRunner

from somass.cli import cli
from somass.trials.db import ResultsDB


def _ra(*args):
    r = CliRunner().invoke(cli, ["experiment", "reach-accuracy", "-n", "2", "--seed", "2", "--json", *args],
                           catch_exceptions=False)
    assert r.exit_code in (0, 1), r.output
    return r


def test_the_pool_and_the_db_give_the_plain_table_and_resume(tmp_path):
    db = tmp_path / "ra.sqlite"
    plain = _ra().stdout
    pooled = _ra("--workers", "2", "--db", str(db))
    assert pooled.stdout == plain
    assert "0 of 2 trials stored, 2 to run" in pooled.stderr
    with ResultsDB(db) as store:
        (key,) = [k for (k,) in store._conn.execute("SELECT key FROM experiments")]
        assert sorted(store.experiment_trials(key)) == [0, 1]
    again = _ra("--db", str(db))
    assert "2 of 2 trials stored, 0 to run" in again.stderr
    assert again.stdout == plain
