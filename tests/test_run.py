"""``somass run``: check first, run, progress per line, score, JSON, trace, frames, exit codes."""
from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass.cli import cli
from somass.execution import read_target_header, read_vplus, yaw_reading
from somass.lang.parser import parse
from somass.data import default_cell

ROOT = Path(__file__).resolve().parents[1]

SHORT = """; one part: sweep, pick, put it down at the centre
CALL sinit()
CALL zpatget(b4.get, RZ(90), -1.5,0.5, RZ(0), -1.5,0.5)
CALL zget(b4.get:RZ(0))
CALL zput(centre)
"""


def _run(*args):
    r = CliRunner().invoke(cli, ["run", *args])
    return r, (json.loads(r.output.strip().splitlines()[-1]) if "--json" in args and r.output.strip() else None)


def test_plan56_runs_every_line_without_a_module_error():
    r, js = _run("plan56", "--seed", "1", "--json")
    assert js["failed_line"] is None and js["error"] is None, js
    text = (ROOT / "plans" / "plan56.txt").read_text().splitlines()
    calls = [n for n, line in enumerate(text, start=1) if line.strip().upper().startswith("CALL")]
    printed = [int(line.split()[0]) for line in r.output.splitlines() if line[:4].strip().isdigit()]
    assert printed == calls
    assert js["yaw_reading"] == "vplus" and r.exit_code == 0  # no target header: ran without error


def test_plan56_verbatim_builds_the_chair():
    """V+ yaws and row.height y numbers: the thesis's own plan builds plans/shapes/chair.shape."""
    r, js = _run("plan56", "--seed", "2", "--shape", str(ROOT / "plans" / "shapes" / "chair.shape"), "--json")
    assert r.exit_code == 0 and js["verified"] is True, r.output
    assert all(p["in_place"] for p in js["parts"].values()) and not js["events"]


def test_plan56_read_right_handed_fails_at_b7s_regrasp():
    r, js = _run("plan56", "--seed", "1", "--yaw", "right", "--json")
    assert r.exit_code == 1 and js["failed_line"] == 33 and "zmanip" in js["error"]


def test_the_planners_chair_verifies():
    r, js = _run(str(ROOT / "plans" / "chair.txt"), "--seed", "3", "--json")
    assert r.exit_code == 0, r.output
    assert js["verified"] is True and js["yaw_reading"] == "right"
    assert set(js["parts"]) == {f"b{i}" for i in range(1, 8)}
    assert all(p["in_place"] and p["position_error_mm"] < 10.0 for p in js["parts"].values())
    assert "verified" in r.output and "b7" in r.output
    assert js["sim_time_s"] > 0 and js["wall_time_s"] > 0


def _without_wall_time(record: dict) -> dict:
    """A trace record less its wall times (the one field a seed cannot fix), nested calls included."""
    out = {k: v for k, v in record.items() if k != "wall_time"}
    if "calls" in out:
        out["calls"] = [_without_wall_time(c) for c in out["calls"]]
    return out


def _trace(path) -> list[dict]:
    return [_without_wall_time(json.loads(line)) for line in path.read_text().splitlines()]


def test_same_seed_gives_the_same_trace(tmp_path):
    plan = tmp_path / "short.txt"
    plan.write_text(SHORT)
    traces = []
    for k in range(2):
        t = tmp_path / f"t{k}.jsonl"
        r, js = _run(str(plan), "--seed", "4", "--trace", str(t), "--json")
        assert r.exit_code == 0, r.output
        traces.append(_trace(t))
    assert traces[0] == traces[1]
    recs = traces[0]
    assert [x["module"] for x in recs] == ["sinit", "zpatget", "zget", "zput"]
    assert all("sim_time" in x and "args" in x for x in recs)
    t3 = tmp_path / "t3.jsonl"
    _run(str(plan), "--seed", "5", "--trace", str(t3))
    assert _trace(t3) != traces[0]


def test_a_module_failure_exits_1_and_names_the_line(tmp_path):
    plan = tmp_path / "bad.txt"
    plan.write_text("CALL sinit()\nCALL zput(centre)\n")
    r, js = _run(str(plan), "--json")
    assert r.exit_code == 1
    assert js["failed_line"] == 2 and "zput: the hand is empty" in js["error"]


def test_a_plan_that_fails_the_check_never_moves(tmp_path):
    plan = tmp_path / "typo.txt"
    plan.write_text("CALL sinit()\nCALL zgett(b4.get)\n")
    r, _ = _run(str(plan))
    assert r.exit_code == 2
    assert "typo.txt:2" in r.output and "sinit" not in r.output.split("error")[0].split("\n")[-1]
    assert "sim s" not in r.output  # nothing ran


@pytest.mark.parametrize("args,needle", [
    (["no-such-plan"], "no such plan"),
    (["plan56", "--cell", "nope.toml"], "nope.toml"),
    (["plan56", "--shape", "nope.shape"], "nope.shape"),
])
def test_bad_input_exits_2(args, needle):
    r, _ = _run(*args)
    assert r.exit_code == 2 and needle in r.output and "Traceback" not in r.output


def test_a_bad_cell_file_names_its_field(tmp_path):
    cell = tmp_path / "c.toml"
    cell.write_text((ROOT / "plans" / "cells" / "default.toml").read_text().replace(
        "get = [260.0, 480.0, 60.0, 0.0]", "get = [260.0]"))
    r, _ = _run("plan56", "--cell", str(cell))
    assert r.exit_code == 2 and "parts.b4.get" in r.output


def test_frames_and_video_of_the_overview(tmp_path):
    plan = tmp_path / "tiny.txt"
    plan.write_text("CALL sinit()\n")
    frames, video = tmp_path / "frames", tmp_path / "run.mp4"
    r, _ = _run(str(plan), "--frames", str(frames), "--video", str(video), "--fps", "4")
    assert r.exit_code == 0, r.output
    pngs = sorted(frames.glob("*.png"))
    assert len(pngs) >= 2 and video.stat().st_size > 1000


def test_target_header_and_yaw_readings():
    data, line = read_target_header('; x\n; somass-target: {"cells": {"b1": [[0,0,0]]}}\nCALL sinit()\n')
    assert line == 2 and data["cells"]["b1"] == [[0, 0, 0]]
    assert read_target_header("CALL sinit()\n") == (None, None)
    assert yaw_reading("auto", True) == "right" and yaw_reading("auto", False) == "vplus"
    assert yaw_reading("right", False) == "right"
    prog = read_vplus(parse("CALL zget(b4.get:RZ(-90):RY(90))\n"))
    call = prog.body[0]
    # RZ's argument is negated; RY's is not.
    assert type(call.args[0].left.right.args[0]).__name__ == "Unary"
    assert type(call.args[0].right.args[0]).__name__ != "Unary"


SHAPES = sorted(p.stem for p in (ROOT / "plans" / "shapes").glob("*.shape"))


@pytest.mark.parametrize("shape", SHAPES)
def test_every_figure_the_planner_plans_is_built(shape, tmp_path):
    """somass plan, then somass run: the figure is verified (one seed each here; the benchmark runs many)."""
    out = tmp_path / f"{shape}.txt"
    r = CliRunner().invoke(cli, ["plan", str(ROOT / "plans" / "shapes" / f"{shape}.shape"), "-o", str(out)])
    assert r.exit_code == 0, f"the planner declines {shape}: {r.output.strip().splitlines()[-1:]}"
    r, js = _run(str(out), "--seed", "0", "--json")
    assert r.exit_code == 0 and js["verified"], (shape, js.get("reasons"), js.get("error"))


@pytest.mark.parametrize("seed", [1, 15])
def test_the_chair_verifies_with_forty_degree_disturbances(seed):
    """±30 mm / ±40° (the issue's range for zpatget): seeds whose fork3, left or right the old sweeps
    squared against their L bottom's diagonal face, so that zget failed."""
    from sim.cell import build
    from sim.score import Target, score
    from somass.execution import execute
    from somass.lang.cellnames import default_cell_path, load_cell_names
    from somass.lang.check import load_checked
    from somass.lang.parser import split_lines

    plan = ROOT / "plans" / "chair.txt"
    text = plan.read_text()
    prog = load_checked(plan, names=load_cell_names(default_cell_path()))
    header, _ = read_target_header(text)
    c = build(default_cell(), seed, disturbance=(30.0, 40.0), cameras=False)
    ex = execute(prog, c.devices, split_lines(text))
    assert ex.failure is None, str(ex.failure)
    s = score(c.world, Target.from_header(header, c.locations, c.spec.cube))
    assert s.verified, s.reasons
    assert max(p.position_error for p in s.parts.values()) < 3.0


@pytest.mark.parametrize("value,why", [("30", "write XY,YAW"), ("30,x", "write XY,YAW"), ("-1,40", ">= 0"),
                                       ("30,nan", ">= 0"), ("1,2,3", "write XY,YAW")])
def test_run_refuses_a_bad_disturbance(value, why):
    r = CliRunner().invoke(cli, ["run", "plan56", "--disturbance", value])
    assert r.exit_code == 2 and "--disturbance" in r.output and why in r.output and "Traceback" not in r.output


def test_run_disturbance_overrides_the_cell_and_is_reported(tmp_path):
    plan = tmp_path / "one.txt"
    plan.write_text(SHORT)
    r, js = _run(str(plan), "--seed", "2", "--disturbance", "0,0", "--json")
    assert r.exit_code == 0 and js["disturbance"] == [0.0, 0.0] and "disturbance ±0 mm ±0 deg" in r.output
    r2, js2 = _run(str(plan), "--seed", "2", "--json")
    assert js2["disturbance"] is None
