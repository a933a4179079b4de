"""``somass experiment stack-two-blocks --workers/--db`` (thesis §6.9 on the trials machinery, §4.1.4).

Trial *i* is built from seed ``S + i`` alone, so one worker and two give the same stacks (all but the wall
and CPU times, which are the machine's); a results database keeps each stack and a second run with it runs
none again and reports the same.
"""
from __future__ import annotations

import json

from click.testing import CliRunner

from somass.cli import cli
from somass.experiments import stack_two_blocks as st

#: the machine's own figures, which differ between runs
TIMES = ("wall_s", "cpu_s", "cpu_full_ms", "cpu_window_ms")


def run(*args: str):
    r = CliRunner().invoke(cli, ["experiment", "stack-two-blocks", "--seed", "3", "--json", *args])
    lines = r.output.strip().splitlines()
    rows = [json.loads(x) for x in lines if x.startswith("{")]
    figures = rows[-2]["figures"]
    return r, rows[:-2], {**rows[-1], **figures}


def untimed(rows):
    return [{k: v for k, v in row.items() if k not in TIMES} for row in rows]


def test_one_worker_and_two_give_the_same_stacks_and_the_db_resumes(tmp_path):
    db1, db2 = str(tmp_path / "one.db"), str(tmp_path / "two.db")
    r1, rows1, s1 = run("-n", "2", "--workers", "1", "--db", db1)
    r2, rows2, s2 = run("-n", "2", "--workers", "2", "--db", db2)
    assert [row["seed"] for row in rows1] == [3, 4] and len(rows2) == 2
    assert untimed(rows1) == untimed(rows2)
    times = ("mean_wall_s", "mean_cpu_s", "hz_full_processing", "hz_window_processing")
    assert {k: v for k, v in s1.items() if k not in times} == {k: v for k, v in s2.items() if k not in times}
    assert s1["n"] == 2 and r1.exit_code == (0 if s1["verified"] == 2 else 1)
    # the second run with the first database runs nothing and reports what was stored, times and all
    r3, rows3, s3 = run("-n", "2", "--workers", "2", "--db", db1)
    assert "2 of 2 stacks stored, 0 to run" in r3.output
    assert rows3 == rows1 and s3 == s1


def test_a_trial_survives_the_json_round_trip():
    t = st.ActiveTrial(3, True, None, None, 1.25, 0.5, 0.1, 1.4, (("align-blocks", 3), ("precise", 2)), 6,
                       ("left",), True, {"view-separate": 2}, 25.0, 400.0, 80.0, 100.0, 20.0, 15.0, 3.2, 0.4)
    assert st.trial_from_json(json.loads(json.dumps(st.trial_to_json(t)))) == t


def test_an_unreadable_db_is_refused_by_name(tmp_path):
    bad = tmp_path / "not.db"
    bad.write_text("this is not a database\n" * 40)
    r = CliRunner().invoke(cli, ["experiment", "stack-two-blocks", "-n", "1", "--db", str(bad)])
    assert r.exit_code == 2 and "not.db" in r.output and "Traceback" not in r.output
