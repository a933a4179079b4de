"""somass trials: a trial is a run, results are stored and resumed, series are kept apart (thesis §4.1.4).

The sensorless chair (``chair`` on the default cell) is the fast plan: about
a second a trial.  Seeds are few, to keep the suite short.
"""
from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass.cli import cli, trial_run
from somass.trials.db import ResultsDB
from somass.trials.spec import TrialSpec

#: Keys of the run summary that measure the machine, not the run.
WALL = ("wall_time_s",)
#: The JSON summary's keys the issue names.
SUMMARY_KEYS = {"n", "verified", "rate", "interval", "sim_time_s_median", "wall_time_s_median", "failures", "db"}


def _strip(d: dict) -> dict:
    return {k: v for k, v in d.items() if k not in WALL}


def _trials(*args: str) -> tuple[int, str, str]:
    r = CliRunner().invoke(cli, ["trials", *args], catch_exceptions=False)
    return r.exit_code, r.stdout, r.stderr


def _run_json(*args: str) -> dict:
    r = CliRunner().invoke(cli, ["run", *args, "--json"], catch_exceptions=False)
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_a_trial_is_the_run_with_that_seed():
    spec = TrialSpec.make("chair")
    assert _strip(trial_run(spec.as_dict(), 3)) == _strip(_run_json("chair", "--seed", "3"))


def test_resume_skips_the_stored_seeds_and_json_summary(tmp_path):
    db = tmp_path / "t.sqlite"
    code, out, _ = _trials("chair", "--seeds", "0:2", "--workers", "1", "--db", str(db))
    assert code == 0 and "2 to run" in out
    code, out, _ = _trials("chair", "--seeds", "0:3", "--workers", "1", "--db", str(db), "--json")
    assert code == 0
    assert "2 stored, 1 to run" in out
    s = json.loads(out.strip().splitlines()[-1])
    assert SUMMARY_KEYS <= set(s)
    assert s["n"] == 3 and s["db"] == str(db.resolve())
    assert s["verified"] == sum(r.verified for r in ResultsDB(db).rows())
    lo, hi = s["interval"]
    assert 0.0 <= lo <= s["rate"] <= hi <= 1.0
    assert f"db: {db.resolve()}" in out


def test_two_plans_and_two_cells_in_one_db_are_kept_apart(tmp_path):
    from somass.data import default_cell, resolve

    db = tmp_path / "t.sqlite"
    plan2 = tmp_path / "chair2.txt"
    plan2.write_text(resolve("plan", "chair").read_text(encoding="utf-8") + "; the same plan, another file\n")
    cell2 = tmp_path / "cell2.toml"
    cell2.write_text(default_cell().read_text(encoding="utf-8") + "# another cell file\n")
    assert _trials("chair", "--seeds", "0:1", "--workers", "1", "--db", str(db))[0] == 0
    code, out, _ = _trials(str(plan2), "--seeds", "0:1", "--workers", "1", "--db", str(db))
    assert code == 0 and "0 stored, 1 to run" in out
    code, out, _ = _trials("chair", "--cell", str(cell2), "--seeds", "0:1", "--workers", "1", "--db", str(db))
    assert code == 0 and "0 stored, 1 to run" in out
    with ResultsDB(db) as store:
        series = store.series()
        assert len(series) == 3
        assert len({s["plan_hash"] for s in series}) == 2 and len({s["cell_hash"] for s in series}) == 2
        assert [len(store.rows(s["key"])) for s in series] == [1, 1, 1]
    code, out, _ = _trials("chair", "--seeds", "0:1", "--workers", "1", "--db", str(db))
    assert "1 stored, 0 to run" in out


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        st = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return st.rsplit(")", 1)[1].split()[0] != "Z"


def test_kill_9_of_the_parent_then_resume_counts_as_an_uninterrupted_run(tmp_path):
    seeds, n = "0:5", 5
    ref = tmp_path / "ref.sqlite"
    assert _trials("chair", "--seeds", seeds, "--workers", "2", "--db", str(ref))[0] == 0
    db = tmp_path / "killed.sqlite"
    cmd = [sys.executable, "-m", "somass", "trials", "chair", "--seeds", seeds, "--workers", "2", "--db", str(db)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp_path)
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 120
        stored = 0
        while time.monotonic() < deadline and proc.poll() is None:
            workers = _children(proc.pid) or workers
            if db.exists():
                try:
                    stored = sqlite3.connect(str(db)).execute("SELECT count(*) FROM trials").fetchone()[0]
                except sqlite3.OperationalError:
                    stored = 0
            if stored >= 2:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the run ended before it could be killed"
        assert 2 <= stored < n
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert workers, "the pool's workers were never seen"
    deadline = time.monotonic() + 15        # orphaned workers end themselves
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not any(_alive(w) for w in workers), "pool workers outlived the killed parent"
    con = sqlite3.connect(str(db))
    assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    for (res,) in con.execute("SELECT result FROM trials"):
        assert "verified" in json.loads(res)            # every stored row is whole
    con.close()
    code, out, _ = _trials("chair", "--seeds", seeds, "--workers", "2", "--db", str(db))
    assert code == 0 and f"{stored} stored, {n - stored} to run" in out

    def table(path):
        with ResultsDB(path) as s:
            return {r.seed: (r.verified, r.failed_line, r.module, r.message, r.sim_time_s, r.parts) for r in s.rows()}
    assert table(db) == table(ref)
    assert len(table(db)) == n

    # kill -9 of a worker: its trials in flight are run again in a new pool, and the run completes
    db2 = tmp_path / "worker-killed.sqlite"
    proc = subprocess.Popen(cmd[:-1] + [str(db2)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path,
                            text=True)
    try:
        deadline = time.monotonic() + 120
        victim = None
        while time.monotonic() < deadline and proc.poll() is None and victim is None:
            kids = _children(proc.pid)
            if kids and db2.exists():
                try:
                    stored = sqlite3.connect(str(db2)).execute("SELECT count(*) FROM trials").fetchone()[0]
                except sqlite3.OperationalError:
                    stored = 0
                if stored >= 1:
                    victim = kids[0]
                    os.kill(victim, signal.SIGKILL)
            time.sleep(0.05)
        assert victim is not None, "no worker was killed"
        out, err = proc.communicate(timeout=180)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, err
    assert "a pool worker died; seeds" in err and "run again in a new pool" in err
    assert table(db2) == table(ref)


@pytest.mark.parametrize("args, message", [
    (["chair", "--seeds", "5:2"], "need 0 <= A < B"),
    (["chair", "--fault", "lightning:0.7"], "did you mean lighting"),
    (["chair", "--fault", "grip-slip:1.5"], "P must be in [0, 1]"),
    (["no-such-plan"], "no such plan"),
])
def test_bad_input_exits_2_with_a_message(tmp_path, args, message):
    code, out, err = _trials(*args, "--db", str(tmp_path / "t.sqlite"))
    assert code == 2
    assert message in out + err
    assert "Traceback" not in out + err


def test_a_bad_part_in_a_fault_is_bad_input(tmp_path):
    code, out, err = _trials("chair", "--seeds", "0:1", "--workers", "1", "--fault", "part-shift:b9,10",
                             "--db", str(tmp_path / "t.sqlite"))
    assert code == 2 and "no part 'b9'" in err


def test_report_of_a_missing_db_exits_2(tmp_path):
    r = CliRunner().invoke(cli, ["trials", "report", str(tmp_path / "none.sqlite")])
    assert r.exit_code == 2 and "no such results database" in r.stderr
