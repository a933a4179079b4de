"""Bad input, hardened: every limit gives a located error, no traceback, no hang (docs/limits.md).

One table per door: plan text (the checker), values at run time (the
evaluator and the module boundary), the target header, and reads (devices,
FIFOs, sparse files).  Each row is a reproducer that once crashed, hung,
took quadratic time or succeeded silently.
"""
import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass.boundedread import ReadRefused, read_bounded
from somass.cli import cli
from somass.context import Context
from somass.devices import Cell
from somass.geometry import Transform
from somass.interpreter import Interpreter, PlanFailure
from somass.lang import limits
from somass.lang.check import check_bytes, check_file, check_text
from somass.lang.evaluate import EvalError, evaluate
from somass.lang.limits import (MAX_ARGS, MAX_BLOCK_DEPTH, MAX_DIAGNOSTICS, MAX_EXPR_DEPTH, MAX_HEADER_DEPTH,
                                MAX_LINE_TOKENS, MAX_NAME_LENGTH, MAX_NUMBER_LENGTH, MAX_PLAN_LINES,
                                MAX_SHAPE_BYTES)
from somass.lang.parser import parse
from somass.lang.target import HeaderError, read_target_header
from somass.lang.vplus import read_vplus
from somass.planner.shape import ShapeError, load_shape
from somass.registry import Registry, behaviour, param

ROOT = Path(__file__).resolve().parents[2]


def invoke(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def nested_ifs(n: int) -> str:
    return "IF 1 THEN\n" * n + "CALL sinit()\n" + "END\n" * n


# --- plan text: (source, line, col, fragment of the first message) -------------------------
PLAN_ROWS = [
    ("nesting 492", nested_ifs(492), MAX_BLOCK_DEPTH + 1, 1, "blocks nested too deeply"),
    ("nesting just over", nested_ifs(MAX_BLOCK_DEPTH + 1), MAX_BLOCK_DEPTH + 1, 1, "blocks nested too deeply"),
    ("while and for count too", "WHILE 1 DO\n" * 20 + "FOR i = 1 TO 2\n" * 20 + "END\n" * 40,
     MAX_BLOCK_DEPTH + 1, 1, "FOR inside 32 levels"),
    ("expression depth", "x = " + "-" * (MAX_EXPR_DEPTH + 1) + "1\n", 1, None, "expression nested too deeply"),
    ("parentheses", "x = " + "(" * 1000 + "1" + ")" * 1000 + "\n", 1, 1, "nested too deeply"),
    ("20,000 arguments", "CALL zget(b4.get" + ",1" * 20_000 + ")\n", 1, None, "too many tokens"),
    ("too many arguments", "CALL zget(b4.get" + ",1" * MAX_ARGS + ")\n", 1, 16 + 2 * MAX_ARGS,
     f"too many arguments ({MAX_ARGS + 1}"),
    ("too many function arguments", "x = TRANS(" + ",".join(["1"] * (MAX_ARGS + 1)) + ")\n", 1, None,
     "too many arguments"),
    ("1 MB of +1", "x = 1" + "+1" * 500_000 + "\n", 1, 4 + MAX_LINE_TOKENS, "too many tokens"),
    ("long name", "x" * (MAX_NAME_LENGTH + 1) + " = 1\n", 1, 1, "name too long"),
    ("long number", "x = " + "1" * (MAX_NUMBER_LENGTH + 1) + "\n", 1, 5, "number too long"),
    ("huge number", "x = 1e999\n", 1, 5, "is too large"),
    ("too many lines", "x = 1\n" * (MAX_PLAN_LINES + 1), MAX_PLAN_LINES + 1, 1, "too many lines"),
    ("4,000 undefined names", "".join(f"y = a{i}\n" for i in range(4000)), 1, 5, "undefined name 'a0'"),
]


@pytest.mark.parametrize("src,line,col,fragment", [r[1:] for r in PLAN_ROWS], ids=[r[0] for r in PLAN_ROWS])
def test_plan_limits_are_located_errors(src, line, col, fragment):
    ds = check_text(src, "p.txt")
    assert ds, "no diagnostic"
    d = ds[0]
    assert fragment in d.message
    assert d.span.line == line
    if col is not None:
        assert d.span.col == col
    assert d.format().startswith(f"p.txt:{line}:{d.span.col}: error: ")


def test_diagnostics_stop_at_the_limit():
    ds = check_text("".join(f"y = a{i}\n" for i in range(4000)), "p.txt")
    assert len(ds) == MAX_DIAGNOSTICS + 1
    assert "too many problems" in ds[-1].message
    ds = check_text("x = = 1\n" * 500, "p.txt")   # syntax errors stop at the limit too
    assert len(ds) == MAX_DIAGNOSTICS + 1 and "too many problems" in ds[-1].message


def test_did_you_mean_still_found_among_many_names():
    src = "".join(f"v{i} = {i}\n" for i in range(20_000)) + "CALL zget(b9.get)\ny = v1999x\n"
    ds = check_text(src, "p.txt")
    assert [d.span.line for d in ds] == [20_001, 20_002]
    assert "did you mean 'b7.get'?" in ds[0].message or "did you mean 'b1.get'?" in ds[0].message
    assert "did you mean 'v1999'?" in ds[1].message


def test_nesting_in_statements_cli(tmp_path):
    p = tmp_path / "n.txt"
    p.write_text(nested_ifs(492))
    r = invoke("check", str(p))
    assert r.exit_code == 1, r.output        # somass check: problems found
    assert r.output.startswith(f"{p}:33:1: error: blocks nested too deeply") and "Traceback" not in r.output
    r = invoke("run", str(p))
    assert r.exit_code == 2, r.output        # somass run: bad input, before anything moves
    assert f"{p}:33:1: error: blocks nested too deeply" in r.output


def deepest_allowed_plan() -> str:
    """Blocks at the depth limit around expressions at the expression limit, of every kind that nests."""
    body = ["x = " + "-" * (MAX_EXPR_DEPTH - 1) + "1",
            "y = " + "+".join(["1"] * MAX_EXPR_DEPTH),
            "z = " + "RZ(" * 1 + "-" * (MAX_EXPR_DEPTH - 3) + "1)",
            "IF " + " AND ".join(["1"] * (MAX_EXPR_DEPTH - 1)) + " THEN",
            "w = RZ(" + "(" * (MAX_EXPR_DEPTH - 3) + "1" + ")" * (MAX_EXPR_DEPTH - 3) + ")",
            "END"]
    return "IF 1 THEN\n" * (MAX_BLOCK_DEPTH - 1) + "\n".join(body) + "\n" + "END\n" * (MAX_BLOCK_DEPTH - 1)


def test_deepest_allowed_plan_walks_with_half_the_stack():
    """Parse, check, the V+ reading and the interpreter all handle the limits with a 500-frame stack."""
    src = deepest_allowed_plan()
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(len(_stack()) + 500)
    try:
        program = parse(src, "deep.txt")
        assert check_text(src, "deep.txt") == []
        vplus = read_vplus(program)
        it = Interpreter(_ctx(), registry=Registry())
        it.run(vplus)
    finally:
        sys.setrecursionlimit(old)
    assert it.vars["x"] == -1.0 and it.vars["y"] == float(MAX_EXPR_DEPTH)
    assert it.vars["w"].isclose(Transform.rz(-1.0))     # the V+ reading negated the RZ at the limit


def _stack():
    f, out = sys._getframe(), []
    while f:
        out.append(f)
        f = f.f_back
    return out


# --- values at run time -------------------------------------------------------------
class _Clock:
    now = 0.0

    def sleep(self, dt):
        self.now += dt


def _ctx():
    return Context(Cell(clock=_Clock(), hand=object(), gripper=object(),
                        locations={"centre": Transform.trans(0, 300, 0)}, constants={"gap": 2.0}))


EVAL_ROWS = [
    ("x = RZ(1e308*2)", 8, "the result of '*' is not a finite number"),
    ("x = 1e308*10 - 1e308*10", 5, "the result of '*' is not a finite number"),
    ("x = -1e308 - 1e308", 5, "the result of '-' is not a finite number"),
    ("x = 1e308 / 1e-10", 5, "the result of '/' is not a finite number"),
    ("x = TRANS(1e308, 0, 0):TRANS(1e308, 0, 0)", 5, "the result of ':' is not a finite transformation"),
]


@pytest.mark.parametrize("src,col,fragment", EVAL_ROWS)
def test_overflow_is_located_at_its_operation(src, col, fragment):
    with pytest.raises(EvalError) as ei:
        evaluate(parse(src).body[0].value, lambda n, s: 0.0)
    assert ei.value.span.col == col and fragment in ei.value.message


def _stub_registry(log):
    reg = Registry()

    @behaviour("put", objective="take a location", registry=reg, params=(param("loc", "transform"),))
    def put(ctx, loc):
        log.append(("put", loc))

    @behaviour("calc", objective="define loc = origin + x cubes", registry=reg,
               params=(param("origin", "transform"), param("loc", "transform", "out"), param("x", "real")))
    def calc(ctx, origin, loc, x):
        loc.set(origin.shift(x * 30.0, 0, 0))

    @behaviour("lift", objective="set loc's z to n cubes", registry=reg,
               params=(param("loc", "transform", "inout"), param("n", "real")))
    def lift(ctx, loc, n):
        x, y, _ = loc.get().position
        loc.set(Transform.trans(x, y, n * 30.0))

    return reg


RUN_ROWS = [
    ("CALL calc(centre, p, 1e308)\nCALL put(p)\n", 1, "calc", "argument 3 (x) is 1e+308, beyond the range"),
    ("CALL calc(centre, p, 1e5)\nCALL put(p)\n", 1, "calc", "wrote p, which is 3e+06 mm away, outside the arm's reach"),
    ("CALL lift(centre, 1e308)\n", 1, "lift", "argument 2 (n) is 1e+308"),
    ("CALL lift(centre, 1e5)\n", 1, "lift", "wrote centre, which is 3e+06 mm away"),
    ("p = TRANS(1e5, 0, 0)\nCALL put(p)\n", 2, "put", "p is 1e+05 mm away, outside the arm's reach"),
    ("s = 1e308*10 - 1e308*10\nFOR i = 1 TO 3 STEP s\nCALL put(centre)\nEND\n", 1, "", "not a finite number"),
    ("FOR i = 1 TO 3 STEP 1e308*10\nCALL put(centre)\nEND\n", 1, "", "not a finite number"),
]


@pytest.mark.parametrize("src,line,module,fragment", RUN_ROWS)
def test_run_time_values_fail_by_name(src, line, module, fragment):
    log = []
    it = Interpreter(_ctx(), registry=_stub_registry(log))
    with pytest.raises(PlanFailure) as ei:
        it.run(parse(src, "r.txt"))
    f = ei.value
    assert (f.line, f.module) == (line, module) and fragment in f.message, str(f)
    assert not [c for c in log if c[0] == "put"]   # nothing moved


@pytest.mark.parametrize("src,fragment", [
    ("CALL sinit()\nCALL zpcalc(centre, b4.put, 1e308, 1.3, 0, 0, drop)\nCALL zput(b4.put)\n",
     "zpcalc: argument 3 (x) is 1e+308"),
    ("CALL sinit()\nCALL zjustz(b4.get, 1e308)\n", "zjustz: argument 2 (n) is 1e+308"),
    ("CALL sinit()\nCALL zjustz(b4.get, 1e5)\n", "zjustz: wrote b4.get, which is 3e+06 mm away, outside the arm's reach"),
    ("x = RZ(1e308*2)\nCALL zget(b4.get:x)\n", "1:8: the result of '*' is not a finite number"),
])
def test_silent_successes_now_fail_in_the_cell(tmp_path, src, fragment):
    p = tmp_path / "v.txt"
    p.write_text(src)
    r = invoke("run", str(p))
    assert r.exit_code == 1, r.output
    assert fragment in r.output and "ran without error" not in r.output and "Traceback" not in r.output


@pytest.mark.parametrize("value,fragment", [
    (float("nan"), "not a finite number"), (float("inf"), "not a finite number"), (2e6, "beyond the range"),
    (Transform.trans(0, 0, 2e4), "outside the arm's reach"),
    (Transform(__import__("numpy").full((4, 4), float("nan"))), "not a finite location"),
])
def test_value_problem(value, fragment):
    assert fragment in limits.value_problem(value)


def test_values_in_range_pass():
    for v in (0.0, -1e6, 1e6, Transform.trans(500, -300, 60), Transform.rz(1e300), "drop", True):
        assert limits.value_problem(v) is None


# --- the target header: (JSON, col, fragment) -------------------------------------------
PREFIX = "; somass-target: "
HEADER_ROWS = [
    ('{"figure": [[0,0,0]], "cube": NaN}', 48, "has NaN"),
    ('{"figure": [[0,0,0]], "cube": Infinity}', 48, "has Infinity"),
    ('{"figure": [[0,0,0]], "cube": -Infinity}', 48, "has -Infinity"),
    ('{"figure": [[0,0,0]], "cube": 1e400}', 48, "beyond the range of a double"),
    ("[" * 1000, 18 + MAX_HEADER_DEPTH, "nested too deeply"),
    ('{"figure": [[0,0,' + "1" * 4301 + "]]}", 35, "integer of 4301 digits"),
    ('{"figure": [[0,0,0]], "cube": 0}', 18, "field cube"),
    ('{"figure": [[0,0,0]], "cube": true}', 18, "field cube"),
    ('{"figure": [[0,0,0.5]]}', 18, "field figure"),
    ('{"figure": [[0,0,5000]]}', 18, "too far out"),
    ('{"cells": {"b1": [[0,0]]}}', 18, "field cells.b1"),
    ('{"cells": [1]}', 18, "field cells"),
    ('{"figure": "chair", "offset": [0, 0.5, 0]}', 18, "field offset"),
    ('{"figure": "chair", "origin": [0, 0, 0]}', 18, "field origin"),
    ('{"figure": "chair", "gap": -1}', 18, "field gap"),
    ('{"figure": "chair", "pads": {"b1": [1]}}', 18, "field pads"),
    ('{"figure": "chair", "extent": [3, 3, 0]}', 18, "field extent"),
    ('{"figure": "chair", "order": [1]}', 18, "field order"),
    ('[1]', 18, "must be a JSON object"),
    ('{bad', 19, "not valid JSON"),
    ('{"figure": "' + "x" * (70 << 10) + '"}', 18, "too large"),
]


@pytest.mark.parametrize("body,col,fragment", HEADER_ROWS, ids=[r[2] for r in HEADER_ROWS])
def test_header_limits_are_located(body, col, fragment):
    with pytest.raises(HeaderError) as ei:
        read_target_header("CALL sinit()\n" + PREFIX + body + "\n", "h.txt")
    assert str(ei.value).startswith(f"h.txt:2:{col}: error: the somass-target header ")
    assert fragment in str(ei.value)


def test_header_of_the_planner_and_strings_with_brackets_pass():
    text = (ROOT / "plans" / "chair.txt").read_text()
    data, line = read_target_header(text)
    assert line == 3 and data["figure"] == "chair" and len(data["cells"]) == 7
    data, _ = read_target_header(PREFIX + '{"figure": [[0,0,0]], "name": "[[[[[[[[[[[[[[{{{{"}')
    assert data["name"].startswith("[[[")


def test_bad_header_stops_a_run_before_anything_moves(tmp_path):
    p = tmp_path / "h.txt"
    p.write_text(PREFIX + '{"figure": [[0,0,0]], "cube": NaN}\nCALL sinit()\n')
    r = invoke("run", str(p))
    assert r.exit_code == 2 and f"{p}:1:48: error:" in r.output and "sim time" not in r.output, r.output


# --- reads ------------------------------------------------------------------------
def test_devices_directories_and_huge_files_are_refused(tmp_path):
    big = tmp_path / "big.shape"
    with open(big, "wb") as fh:
        fh.truncate(1 << 30)            # sparse: 1 GB claimed, nothing written
    for path, fragment in [("/dev/zero", "character device"), (str(tmp_path), "directory"),
                           (str(big), "too large"), (str(tmp_path / "none"), "no such file")]:
        with pytest.raises(ReadRefused) as ei:
            read_bounded(path, 1000)
        assert fragment in ei.value.message
    assert "character device" in check_file("/dev/zero")[0].message
    with pytest.raises(ShapeError) as ei:
        load_shape(big)
    assert "too large" in str(ei.value) and str(ei.value).startswith(f"{big}:1:")


def test_a_file_that_grows_is_cut_at_the_limit(tmp_path):
    p = tmp_path / "f"
    p.write_bytes(b"x" * 100)
    assert read_bounded(p, 100) == b"x" * 100
    with pytest.raises(ReadRefused):
        read_bounded(p, 99)


@pytest.mark.parametrize("args,code,fragment", [
    (["check", "/dev/zero"], 1, "/dev/zero:1:1: error: is a character device"),
    (["solve", "/dev/zero"], 2, "/dev/zero:1: error: cannot read the file: is a character device"),
])
def test_dev_zero_cli(args, code, fragment):
    r = invoke(*args)
    assert r.exit_code == code and fragment in r.output, r.output


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this platform")
def test_a_fifo_is_refused_not_waited_on(tmp_path):
    fifo = tmp_path / "pipe.txt"
    os.mkfifo(fifo)
    code = ("from somass.lang.check import check_file; from somass.planner.shape import load_shape, ShapeError\n"
            f"print(check_file({str(fifo)!r})[0].message)\n"
            f"try:\n    load_shape({str(fifo)!r})\nexcept ShapeError as e:\n    print(e)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("named pipe (FIFO)") == 2


def test_shape_text_limit():
    from somass.planner.shape import parse_shape

    with pytest.raises(ShapeError) as ei:
        parse_shape("#" * (MAX_SHAPE_BYTES + 1))
    assert "too large" in ei.value.message


def test_check_bytes_of_a_megabyte_is_one_error():
    ds = check_bytes(b"CALL zget(b4.get" + b",1" * 500_000 + b")\n", "a.txt")
    assert len(ds) == 1 and "too many tokens" in ds[0].message
