"""somass experiment vision-assembly: the §4.7 reliability test (planned figures, every part by reach).

The thesis: "running the Soma assembly 2 times for each of 6 plans, a total of
12 runs ... All runs were successful" (§4.7).  The pure part (the schedule,
the count, the interval, the taxonomy, resuming) is tested with a fake
runner; the command is run for real on one assembly, with a results database
that a second run resumes from without running anything again.
"""
import json

import pytest
from click.testing import CliRunner

from somass.cli import cli
from somass.experiments import vision_assembly as va
from somass.trials.summary import wilson

FAILED = {"b3": "zput: stopped 31.0 mm above its place", "b6": "find-part: no good edge (tried 3 times)"}


def fake_result(figure: str, seed: int) -> dict:
    """A run's JSON summary: seeds divisible by 5 fail, alternately in zput and in find-part."""
    if seed % 5:
        return {"ok": True, "verified": True, "parts": [{}], "sim_time_s": 10.0, "wall_time_s": 1.0}
    part = "b3" if seed % 10 == 0 else "b6"
    module, message = FAILED[part].split(": ", 1)
    return {"ok": False, "verified": False, "parts": [{}], "error": f"{figure}.txt:12:1: {module}: {message}",
            "failed_line": 12, "sim_time_s": 5.0, "wall_time_s": 0.5}


class FakeRunner:
    def __init__(self, plans):
        self.figure_of = {plan: fig for fig, (plan, _) in plans.items()}
        self.calls: list[list[tuple[str, int]]] = []

    def __call__(self, runs, on_result):
        self.calls.append([(self.figure_of[plan], seed) for seed, plan in runs])
        for seed, plan in reversed(list(runs)):        # a pool returns in any order
            on_result(seed, fake_result(self.figure_of[plan], seed))


PLANS = {f: (f"/p/{f}.txt", f"/s/{f}.shape") for f in ("chair", "bathtub", "bench")}


def test_schedule_is_figure_i_mod_p_with_seed_s_plus_i():
    assert va.schedule(("chair", "bathtub", "bench"), 5, 1000) == [
        (0, "chair", 1000), (1, "bathtub", 1001), (2, "bench", 1002), (3, "chair", 1003), (4, "bathtub", 1004)]


def test_summary_counts_the_interval_and_the_taxonomy():
    runner = FakeRunner(PLANS)
    seen = []
    rep = va.run(PLANS, 21, 1000, runner, on_trial=seen.append)
    s = rep.summary()
    # seeds 1000..1020: 1000, 1005, 1010, 1015, 1020 fail (5 of 21)
    assert (s["n"], s["verified"]) == (21, 16)
    assert s["rate"] == round(16 / 21, 4)
    assert s["interval"] == [round(x, 4) for x in wilson(16, 21)]
    assert s["failures"] == [
        {"module": "zput", "assumption": "stopped # mm above its place", "count": 3, "seeds": [1000, 1010, 1020]},
        {"module": "find-part", "assumption": "no good edge (tried # times)", "count": 2, "seeds": [1005, 1015]}]
    assert s["figures"] == {"chair": {"runs": 7, "verified": 5}, "bathtub": {"runs": 7, "verified": 6},
                            "bench": {"runs": 7, "verified": 5}}
    assert s["seeds"] == [1000, 1020]
    assert s["thesis"] == {"runs": 12, "verified": 12, "plans": 6}
    assert s["cell"] == ""
    assert sorted(t.index for t in seen) == list(range(21))          # every trial reported as it finished
    # one series, in the experiment's order (a stopped experiment has done a prefix), the figures in turn
    assert len(runner.calls) == 1
    assert runner.calls[0][:4] == [("chair", 1000), ("bathtub", 1001), ("bench", 1002), ("chair", 1003)]
    assert [seed for _, seed in runner.calls[0]] == list(range(1000, 1021))
    assert [t.figure for t in rep.trials[:4]] == ["chair", "bathtub", "bench", "chair"]


def test_trials_already_done_are_not_run_again():
    first = va.run(PLANS, 6, 1000, FakeRunner(PLANS))
    runner = FakeRunner(PLANS)
    done = {t.index: t for t in first.trials[:4]}
    again = va.run(PLANS, 6, 1000, runner, done=done)
    assert runner.calls == [[("bathtub", 1004), ("bench", 1005)]]
    assert again.summary() == first.summary()


def test_a_runner_that_loses_a_seed_is_an_error_not_a_count():
    def lossy(runs, on_result):
        for seed, _ in list(runs)[1:]:
            on_result(seed, fake_result("chair", seed))

    with pytest.raises(ValueError, match="no result for seeds"):
        va.run(PLANS, 3, 1000, lossy)


def test_seed_trial_runs_each_seed_with_its_own_series():
    spec = {"by_seed": {"7": {"plan": "a.txt"}, "8": {"plan": "b.txt"}}}
    assert va.seed_trial(lambda sp, seed: {"plan": sp["plan"], "seed": seed}, spec, 8) == {"plan": "b.txt", "seed": 8}


def test_table_stands_beside_the_thesis():
    text = va.table(va.run(PLANS, 12, 1000, FakeRunner(PLANS)))
    assert "thesis        12        12   100.0 %" in text
    assert "all           12         9" in text
    assert "zput: stopped # mm above its place  2  seeds [1000, 1010]" in text


@pytest.mark.parametrize("args, message", [
    (["--plans", "9"], "--plans"),
    (["-n", "0"], "-n"),
    (["--cell", "no-such-cell"], "no-such-cell"),
])
def test_bad_input_is_a_message_not_a_traceback(args, message):
    r = CliRunner().invoke(cli, ["experiment", "vision-assembly"] + args)
    assert r.exit_code == 2, r.output
    assert message in r.output and "Traceback" not in r.output


def test_two_figures_by_reach_in_a_pool_counted_and_resumed(tmp_path):
    """Two real assemblies (the chair, seed 1000; the bathtub, seed 1001) in a pool of two workers;
    the second run finds both in the database and runs nothing."""
    db = str(tmp_path / "va.sqlite")
    args = ["experiment", "vision-assembly", "--plans", "2", "-n", "2", "--workers", "2", "--json", "--db", db]
    r = CliRunner().invoke(cli, args)
    lines = r.stdout.strip().splitlines()
    trials, summary = [json.loads(x) for x in lines[-3:-1]], json.loads(lines[-1])
    assert [(t["index"], t["figure"], t["seed"]) for t in trials] == [(0, "chair", 1000), (1, "bathtub", 1001)]
    k = sum(t["verified"] for t in trials)
    assert summary["n"] == 2 and summary["verified"] == k and summary["cell"] == "default"
    assert summary["interval"] == [round(x, 4) for x in wilson(k, 2)]
    assert summary["figures"] == {t["figure"]: {"runs": 1, "verified": int(t["verified"])} for t in trials}
    assert sorted(s for g in summary["failures"] for s in g["seeds"]) == [t["seed"] for t in trials
                                                                          if not t["verified"]]
    assert r.exit_code == (0 if k == 2 else 1), r.output[-1500:]
    assert all(t["sim_time_s"] > 0 for t in trials)
    again = CliRunner().invoke(cli, args)
    assert "seed 100" not in again.stderr          # nothing ran: both were stored
    assert again.stdout.strip().splitlines()[-1] == lines[-1]
