"""The run pipeline as library objects: prepare → execute → score (somass.run), and what somass run prints.

The golden files are ``somass run chair --seed 3 --json`` as it printed
before the pipeline was split (wall times masked, the plan's path written
``<bundled chair>``): the refactor must not change a line of it.
"""
from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass import data
from somass.cli import cli, open_session
from somass.run import RunError, RunReport, prepare, run_prepared, run_trial
from somass.run.progress import BoundedLines

GOLDEN = Path(__file__).resolve().parent / "golden"
CHAIR = str(data.items("plan")["chair"])


def _mask(text: str) -> list[str]:
    """Wall times out, the bundled chair's path as a placeholder (as the golden file was made)."""
    out = []
    for line in text.splitlines():
        line = re.sub(r"wall time [0-9.]+ s", "wall time <W> s", line)
        m = re.match(r"^(\s*\d+\s+[-0-9.na]+)\s+([0-9.]+)(  .*)$", line)
        if m:
            # one placeholder whatever the wall time's width (a loaded machine passes 10 s and 100 s)
            line = m.group(1) + "  <W>" + m.group(3)
        out.append(line.replace(CHAIR, "<bundled chair>"))
    return out


def _golden_summary() -> dict:
    return json.loads((GOLDEN / "chair3-summary.json").read_text())


def _comparable(summary: dict) -> dict:
    s = dict(summary)
    assert isinstance(s.pop("wall_time_s"), float)
    assert s["plan"] == CHAIR
    s["plan"] = "<bundled chair>"
    return s


@pytest.fixture(scope="module")
def chair3():
    r = CliRunner().invoke(cli, ["run", "chair", "--seed", "3", "--json"])
    assert r.exit_code == 0, r.output[-1500:]
    return r.output


def test_somass_run_prints_what_it_printed_before(chair3):
    *lines, last = chair3.strip().splitlines()
    assert _mask("\n".join(lines)) == (GOLDEN / "chair3-stdout.txt").read_text().splitlines()
    assert _comparable(json.loads(last)) == _golden_summary()


def test_the_trial_api_returns_the_json_summary_of_somass_run(chair3):
    got = run_trial("chair", open_session, seed=3)
    assert _comparable(got) == _golden_summary()
    assert _comparable(got) == _comparable(json.loads(chair3.strip().splitlines()[-1]))


def test_the_report_is_typed_and_frozen():
    rep = run_prepared(prepare("chair", seed=3), open_session)
    assert isinstance(rep, RunReport) and rep.verified and rep.ok and len(rep.parts) == 7
    with pytest.raises(dataclasses.FrozenInstanceError):
        rep.ok = False  # type: ignore[misc]
    assert _comparable(rep.to_json()) == _golden_summary()


class Lines:
    """A progress callback that keeps what it was told."""

    def __init__(self):
        self.started_with, self.records = None, []

    def started(self, prepared):
        self.started_with = prepared

    def line(self, record):
        self.records.append(record)


def test_progress_goes_through_the_callback_and_the_library_prints_nothing(capsys, tmp_path):
    plan = tmp_path / "loop.txt"
    plan.write_text("x = 0\nFOR i = 1 TO 300\nx = x + i\nEND\n")
    seen = Lines()
    rep = run_prepared(prepare(str(plan), seed=0), open_session, seen)
    assert capsys.readouterr().out == ""
    assert seen.started_with is not None and seen.started_with.plan_path == plan
    assert len(seen.records) == rep.lines_executed == 1 + 301 + 300  # x = 0; the FOR's 301 tests; 300 bodies
    assert rep.ok and not rep.scored and rep.error is None


@pytest.mark.parametrize("count, first, every, shown", [
    (10, 5, 100, 5 + 1 + 1),           # five rows, the note, and the closing count
    (1000, 10, 250, 10 + 1 + 3 + 1),   # ten rows, the note, summaries at 260, 510, 760, the closing count
    (5, 5, 100, 5),                    # a run that fits prints every row and nothing more
])
def test_progress_output_is_bounded(count, first, every, shown, tmp_path):
    from somass.run.execute import LineRecord

    out: list[str] = []
    b = BoundedLines(out.append, first=first, every=every)
    for k in range(count):
        b.line(LineRecord(k + 1, float(k), 0.0, "x = x + 1"))
    out += b.finish()
    assert len(out) == shown
    assert out[:first] == [f"{k + 1:4d} {float(k):8.2f} {0.0:7.2f}  x = x + 1" for k in range(min(first, count))]
    if count > first:
        assert out[-1] == f"     … {count} statements executed in all, {count - first} not shown one by one"


def test_the_trace_streams_to_its_file_and_is_not_kept(tmp_path, monkeypatch):
    import somass.run.pipeline as pipeline

    kept = []
    real = pipeline.execute

    def spy(*args, **kw):
        ex = real(*args, **kw)
        kept.append((kw.get("keep_trace"), ex.trace))
        return ex

    monkeypatch.setattr(pipeline, "execute", spy)
    trace = tmp_path / "t.jsonl"
    rep = run_prepared(prepare("chair", seed=3, trace=str(trace)), open_session)
    recs = [json.loads(line) for line in trace.read_text().splitlines()]
    assert len(recs) == rep.lines_executed == 41
    assert kept == [(False, ())]


@pytest.mark.parametrize("value, words", [
    ("1e308,0", "more than 150 mm"),
    ("0,1e308", "more than 180"),
    ("inf,0", "finite"),
    ("151,0", "more than 150 mm"),
])
def test_a_disturbance_the_cell_cannot_honour_is_refused_by_name(value, words):
    r = CliRunner().invoke(cli, ["run", "plan56", "--disturbance", value])
    assert r.exit_code == 2 and "--disturbance" in r.output and words in r.output, r.output
    assert "Traceback" not in r.output and "high - low" not in r.output


def test_a_negative_zero_disturbance_is_zero(tmp_path):
    plan = tmp_path / "one.txt"
    plan.write_text("CALL sinit()\n")
    r = CliRunner().invoke(cli, ["run", str(plan), "--disturbance", "-0,-0", "--json"])
    assert r.exit_code == 0, r.output
    assert "disturbance ±0 mm ±0 deg" in r.output and json.loads(r.output.splitlines()[-1])["disturbance"] == [0, 0]


@pytest.mark.parametrize("kw, words", [
    ({"plan": "no-such-plan"}, "no such plan file"),
    ({"plan": "chair", "cell": "nosuch.toml"}, "no such cell file"),
    ({"plan": "chair", "shape": "nosuch"}, "no such shape file"),
    ({"plan": "chair", "trace": "/no/such/dir/t.jsonl"}, "no such directory"),
    ({"plan": "chair", "video": "v.avi"}, "must be an .mp4"),
    ({"plan": "chair", "frames": "/no/such/dir/frames"}, "no such directory"),
    ({"plan": "chair", "yaw": "sideways"}, "unknown yaw reading"),
])
def test_prepare_refuses_bad_input_before_anything_moves(kw, words):
    plan = kw.pop("plan")
    with pytest.raises(RunError, match=words):
        prepare(plan, **kw)


def test_the_trace_of_chair_seed_3_is_what_it_was(tmp_path):
    """Every module call of the golden run, argument for argument (wall times and nested sub-calls aside:
    the golden trace predates them)."""
    trace = tmp_path / "t.jsonl"
    r = CliRunner().invoke(cli, ["run", "chair", "--seed", "3", "--trace", str(trace)])
    assert r.exit_code == 0, r.output[-1500:]

    def top(line: str) -> dict:
        return {k: v for k, v in json.loads(line).items() if k not in ("wall_time", "calls")}

    got = [top(line) for line in trace.read_text().splitlines()]
    want = [top(line) for line in (GOLDEN / "chair3-trace.jsonl").read_text().splitlines()]
    assert len(got) == len(want) == 41
    assert got == want
