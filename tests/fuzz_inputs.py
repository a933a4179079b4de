"""Random bad input, as an outsider would write it: plans, shapes and target headers (docs/limits.md).

Shared by the property tests (``tests/test_fuzz_front_end.py``, a few hundred
examples in CI) and the long campaigns (``tests/benchmarks/fuzz.py --n N``).
Every generator takes a seeded :class:`random.Random`, so a failing input is
reproduced from its seed.  Each ``run_*`` function feeds one input to one
door and returns an outcome name; an uncaught exception is *not* caught here
(the caller counts it as ``uncaught:<type>``), and a diagnostic that names
no line and column is the outcome ``unlocated``.
"""
from __future__ import annotations

import json
import random
import re
from functools import cache
from pathlib import Path

from somass.lang.limits import MAX_ARGS, MAX_BLOCK_DEPTH, MAX_EXPR_DEPTH, MAX_NAME_LENGTH, MAX_NUMBER_LENGTH

ROOT = Path(__file__).resolve().parents[1]

#: Statements a fuzzed plan may execute under the stub modules before it is stopped (a loop is fine).
STUB_MAX_STEPS = 2_000

_WORDS = ["CALL", "zget", "zpcalc", "zput", "zjustz", "zmanip", "zpatget", "sinit", "reach", "(", ")", ",", ":",
          "RZ", "RY", "RX", "TRANS", "SHIFT", "INVERSE", "NULL", "b4.get", "b4.put", "b1.get", "centre", "table",
          "gap", "drop", "cube", "=", "==", "<>", "<=", "-", "+", "*", "/", "1", "0.5", "1e308", "1e-308", "-1.5",
          "IF", "THEN", "ELSE", "END", "WHILE", "DO", "FOR", "TO", "STEP", "SET", "AND", "OR", "NOT", ".END",
          ".PROGRAM", ";", "\n", " ", "\r\n", "\t", "é", "'", "@", "\x00", "x", "i", "nan", "inf"]
_CELL_REALS = ["1", "0", "2.5", "-3", "1e308", "1e-320", "1e5", "gap", "cube", "x", "i", "0.000001"]
_CELL_LOCS = ["centre", "table", "b1.get", "b4.get", "b7.get", "NULL", "p"]


@cache
def _sample_plans() -> tuple[str, ...]:
    return tuple(p.read_text(encoding="utf-8") for p in sorted((ROOT / "plans").glob("*.txt")))


@cache
def _sample_shapes() -> tuple[str, ...]:
    return tuple(p.read_text(encoding="utf-8") for p in sorted((ROOT / "plans" / "shapes").glob("*.shape")))


@cache
def _chair_header() -> str:
    for line in (ROOT / "plans" / "chair.txt").read_text(encoding="utf-8").splitlines():
        if "somass-target:" in line:
            return line.split("somass-target:", 1)[1].strip()
    raise AssertionError("plans/chair.txt has no somass-target header")


# --- plans ------------------------------------------------------------------------
def _real(r: random.Random, depth: int) -> str:
    if depth <= 0 or r.random() < 0.35:
        return r.choice(_CELL_REALS)
    op = r.random()
    if op < 0.4:
        return f"{_real(r, depth - 1)} {r.choice('+-*/')} {_real(r, depth - 1)}"
    if op < 0.6:
        return f"-{_real(r, depth - 1)}"
    if op < 0.8:
        return f"({_real(r, depth - 1)})"
    return r.choice(_CELL_REALS)


def _loc(r: random.Random, depth: int) -> str:
    if depth <= 0 or r.random() < 0.35:
        return r.choice(_CELL_LOCS)
    op = r.random()
    if op < 0.3:
        return f"{_loc(r, depth - 1)}:{_loc(r, depth - 1)}"
    if op < 0.5:
        return f"{r.choice(['RX', 'RY', 'RZ'])}({_real(r, depth - 1)})"
    if op < 0.7:
        return f"TRANS({_real(r, depth - 1)}, {_real(r, depth - 1)}, {_real(r, depth - 1)})"
    if op < 0.85:
        return f"SHIFT({_loc(r, depth - 1)}, {_real(r, depth - 1)}, {_real(r, depth - 1)}, {_real(r, depth - 1)})"
    return f"INVERSE({_loc(r, depth - 1)})"


_CALLS = {  # module -> argument kinds ('o' a written variable)
    "sinit": "", "zjustz": "lr", "zpcalc": "lorrrrs", "zget": "l", "zpick": "l", "zput": "l",
    "zpatget": "llrrlrr", "zmanip": "llrrrlrrr",
}


def _stmt(r: random.Random, depth: int, blocks: int) -> list[str]:
    k = r.random()
    if k < 0.35:
        name = r.choice(list(_CALLS))
        kinds = _CALLS[name]
        if r.random() < 0.1:  # a wrong arity now and then
            kinds = kinds[: r.randrange(len(kinds) + 1)] + "r" * r.randrange(3)
        args = [r.choice(["p", "b4.put", "b4.get"]) if c in "o" else "drop" if c == "s"
                else _loc(r, depth) if c == "l" else _real(r, depth) for c in kinds]
        return [f"CALL {name}({', '.join(args)})"]
    if k < 0.6:
        target = r.choice(["x", "i", "p", "b4.put", "y.z"])
        return [f"{'SET ' if r.random() < 0.2 else ''}{target} = {(_loc if target in ('p', 'b4.put') else _real)(r, depth)}"]
    if blocks <= 0:
        return ["x = 1"]
    body = [s for _ in range(r.randrange(1, 4)) for s in _stmt(r, depth, blocks - 1)]
    if k < 0.75:
        cond = f"{_real(r, 2)} {r.choice(['<', '>', '==', '<>', '<=', '>='])} {_real(r, 2)}"
        if r.random() < 0.3:
            cond = f"NOT {cond} AND {_real(r, 1)}"
        tail = ["ELSE", "x = 2"] if r.random() < 0.3 else []
        return [f"IF {cond} THEN", *body, *tail, "END"]
    if k < 0.85:
        return [f"WHILE i < {_real(r, 1)} DO", "i = i + 1", *body, "END"]
    step = f" STEP {_real(r, 2)}" if r.random() < 0.5 else ""
    return [f"FOR i = {_real(r, 1)} TO {_real(r, 1)}{step}", *body, "END"]


def structured_plan(r: random.Random) -> str:
    """A plan of the language's own statements with random values: it often checks clean."""
    lines = ["i = 0", "x = 0", "p = centre"]
    if r.random() < 0.2:
        lines.insert(0, ".PROGRAM fuzz()")
    for _ in range(r.randrange(1, 12)):
        lines += _stmt(r, r.randrange(0, 5), r.randrange(0, 4))
    if r.random() < 0.2:
        lines.append(".END")
    return "\n".join(lines) + "\n"


def _edge_plan(r: random.Random) -> str:
    """Plans at and over the limits: deep blocks, deep expressions, long names, many arguments."""
    k = r.randrange(8)
    n = r.choice([MAX_BLOCK_DEPTH - 1, MAX_BLOCK_DEPTH, MAX_BLOCK_DEPTH + 1, 492])
    if k == 0:
        opener = r.choice(["IF 1 THEN", "WHILE 0 DO", "FOR i = 1 TO 1"])
        return f"{opener}\n" * n + "x = 1\n" + "END\n" * r.choice([n, n - 1, n + 1])
    d = r.choice([MAX_EXPR_DEPTH - 2, MAX_EXPR_DEPTH - 1, MAX_EXPR_DEPTH, MAX_EXPR_DEPTH + 1, 1000])
    if k == 1:
        return "x = " + r.choice(["-", "+", "- +"]) * d + "1\n"
    if k == 2:
        return "x = " + "(" * d + "1" + ")" * r.choice([d, d - 1, d + 1]) + "\n"
    if k == 3:
        return "p = " + "RZ(" * d + "1" + ")" * d + "\n"
    if k == 4:
        return "x = " + "+".join(["1"] * d) + "\n"
    if k == 5:
        return r.choice(["a", "b4.", "_"]) * r.choice([MAX_NAME_LENGTH, MAX_NAME_LENGTH + 1, 5000]) + " = 1\n"
    if k == 6:
        return "x = " + "9" * r.choice([MAX_NUMBER_LENGTH, MAX_NUMBER_LENGTH + 1, 4301]) + "\n"
    return "CALL zget(b4.get" + ",1" * r.choice([MAX_ARGS - 1, MAX_ARGS, 20_000]) + ")\n"


def _mutated_plan(r: random.Random) -> str:
    lines = r.choice(_sample_plans()).splitlines()
    for _ in range(r.randrange(1, 6)):
        if not lines:
            lines = [""]
        i = r.randrange(len(lines))
        op = r.randrange(5)
        if op == 0:
            del lines[i]
        elif op == 1:
            lines.insert(i, lines[r.randrange(len(lines))])
        elif op == 2 and lines[i]:
            j = r.randrange(len(lines[i]))
            lines[i] = lines[i][:j] + r.choice(_WORDS) + lines[i][j + 1:]
        elif op == 3:
            lines[i] = re.sub(r"\d+(\.\d+)?", lambda m: r.choice(["1e308", "0", "-1e5", "nan", m.group()]), lines[i])
        elif lines:
            lines = lines[: r.randrange(len(lines)) + 1]
    return "\n".join(lines) + r.choice(["\n", "", "\r\n"])


def random_plan(r: random.Random) -> bytes:
    """One fuzzed plan, as bytes."""
    k = r.random()
    if k < 0.35:
        text = structured_plan(r)
    elif k < 0.6:
        text = _mutated_plan(r)
    elif k < 0.75:
        text = " ".join(r.choice(_WORDS) for _ in range(r.randrange(80)))
    elif k < 0.85:
        text = _edge_plan(r)
    elif k < 0.9:
        return bytes(r.randrange(256) for _ in range(r.randrange(200)))
    else:
        text = structured_plan(r) * r.choice([1, 10, 100])
    return text.encode("utf-8", "surrogatepass")


# --- shapes ------------------------------------------------------------------------
def random_shape(r: random.Random) -> str:
    """One fuzzed .shape text: mutations of the bundled figures, random grids, odd lines."""
    k = r.random()
    if k < 0.5:
        lines = r.choice(_sample_shapes()).splitlines()
        for _ in range(r.randrange(1, 5)):
            i = r.randrange(len(lines) or 1)
            op = r.randrange(5)
            if op == 0 and lines:
                del lines[i]
            elif op == 1:
                lines.insert(i, r.choice(["", "name: x", "; c", "###", "..#", "#" * r.randrange(40), "name:"]))
            elif op == 2 and lines and lines[i]:
                j = r.randrange(len(lines[i]))
                lines[i] = lines[i][:j] + r.choice("#. x\t;é\x00") + lines[i][j + 1:]
            elif op == 3 and lines:
                lines[i] = lines[i] * r.randrange(1, 30)
            else:
                lines = lines * r.randrange(1, 4)
        return "\n".join(lines) + "\n"
    if k < 0.85:
        nx, ny, nz = (r.randrange(1, 8) for _ in range(3))
        p = r.random()
        layers = ["\n".join("".join("#" if r.random() < p else "." for _ in range(nx)) for _ in range(ny))
                  for _ in range(nz)]
        return (f"name: f{r.randrange(99)}\n" if r.random() < 0.5 else "") + "\n\n".join(layers) + "\n"
    return "".join(r.choice("#.\n ;name:\t") for _ in range(r.randrange(300)))


# --- target headers ----------------------------------------------------------------
def _json_value(r: random.Random, depth: int):
    k = r.random()
    if depth <= 0 or k < 0.3:
        return r.choice([0, 1, -1, 30.0, 2.5, 1e308, -1e308, 10 ** 20, True, None, "centre", "chair", "b1", [],
                         {}, [0, 0, 0], 5000])
    if k < 0.65:
        return [_json_value(r, depth - 1) for _ in range(r.randrange(5))]
    return {r.choice(["figure", "cells", "cube", "gap", "pads", "offset", "origin", "extent", "b1", "x"]):
            _json_value(r, depth - 1) for _ in range(r.randrange(5))}


def random_header(r: random.Random) -> str:
    """One fuzzed ``; somass-target:`` JSON text (the part after the colon)."""
    k = r.random()
    if k < 0.4:
        data = json.loads(_chair_header())
        for _ in range(r.randrange(1, 4)):
            key = r.choice(list(data) + ["figure", "cells", "parts"])
            data[key] = _json_value(r, r.randrange(4))
        return json.dumps(data)
    if k < 0.6:
        text = _chair_header()
        for _ in range(r.randrange(1, 4)):
            j = r.randrange(len(text))
            text = text[:j] + r.choice(["NaN", "Infinity", "-Infinity", "1e999", "9" * 30, "[", "]", "{", "}",
                                        '"', ",", "\\", "-", "0"]) + text[j + 1:]
        return text
    if k < 0.8:
        return json.dumps(_json_value(r, r.randrange(6)))
    d = r.choice([7, 8, 9, 1000])
    return r.choice(["[" * d + "]" * d, '{"figure": ' + "[" * d + "]" * d + "}",
                     '{"figure": [[0,0,' + "1" * r.choice([9, 10, 4301]) + "]]}"])


# --- outcomes: one input into one door --------------------------------------------------
_LOCATED = re.compile(r"^[^\n]*:\d+:\d+: error: ")


def run_check(data: bytes) -> str:
    """``somass check`` on *data*: ``clean``, ``diagnostics``, or ``unlocated``."""
    from somass.lang.check import check_bytes

    ds = check_bytes(data, "fuzz.txt")
    return _located(ds) if ds else "clean"


def _located(ds) -> str:
    for d in ds:
        if d.span.line < 1 or d.span.col < 1 or not _LOCATED.match(d.format()):
            return "unlocated"
    return "diagnostics"


@cache
def _stub_world():
    """A registry of every plan-callable module with a stub implementation, and the default cell's names."""
    from somass.geometry import Transform
    from somass.lang.cellnames import default_cell_path, load_cell_names
    from somass.registry import Kind, Mode, Ref, Registry, default_registry

    reg = Registry()
    for spec in default_registry():
        if not spec.plan_callable:
            continue

        def impl(ctx, *args, _spec=spec):
            # Like zpcalc: a written location is the first location given, shifted by the reals in cubes.
            locs = [a for a in args if isinstance(a, Transform)]
            reals = [a for a in args if isinstance(a, float)]
            for p, a in zip(_spec.params, args):
                if isinstance(a, Ref) and p.mode is not Mode.IN:
                    if p.kind is Kind.TRANSFORM:
                        base = locs[0] if locs else Transform.identity()
                        a.set(base.shift(*(30.0 * v for v in (reals + [0.0, 0.0, 0.0])[:3])))
                    elif p.kind is Kind.REAL:
                        a.set(sum(reals))
            return None

        reg.register(spec, impl)
    names = load_cell_names(default_cell_path())
    return reg, names


def run_plan_stubbed(data: bytes) -> str:
    """The front end of ``somass run``: check, then run under stub modules (no cell, no physics).

    ``clean-ran``, ``clean-failed`` (a located :class:`PlanFailure`), or the check's outcome.
    """
    from somass.context import Context
    from somass.devices import Cell
    from somass.geometry import Transform
    from somass.interpreter import Interpreter, PlanFailure
    from somass.lang.check import check_program
    from somass.lang.errors import PlanError
    from somass.lang.parser import parse, split_lines
    from somass.lang.source import decode_plan
    from somass.lang.vplus import read_vplus

    reg, names = _stub_world()   # the real modules' specs, so the check is the real one
    try:
        text = decode_plan(data, "fuzz.txt")
        program = parse(text, "fuzz.txt")
    except PlanError as e:
        return _located(e.diagnostics)
    ds = check_program(program, split_lines(text), reg, names)
    if ds:
        return _located(ds)
    if data[:1] in b"IiWwFfCc":  # about half the plans are read the V+ way, as plan56 is
        program = read_vplus(program)
    values = names.values()
    cell = Cell(clock=_StubClock(), hand=object(), gripper=object(),
                locations={k: v for k, v in values.items() if isinstance(v, Transform)},
                constants={k: v for k, v in values.items() if not isinstance(v, Transform)})
    it = Interpreter(Context(cell), registry=reg, max_steps=STUB_MAX_STEPS)
    try:
        it.run(program)
    except PlanFailure as f:
        if f.line < 1 or f.col < 1 or not re.match(r"^fuzz\.txt:\d+:\d+: ", str(f)):
            return "unlocated"
        return "clean-failed"
    return "clean-ran"


class _StubClock:
    now = 0.0

    def sleep(self, dt):
        self.now += dt


def run_shape(text: str) -> str:
    """The shape loader on *text*: ``ok``, ``shape-error`` (located), or ``unlocated``."""
    from somass.planner.shape import ShapeError, parse_shape

    try:
        parse_shape(text, "fuzz.shape")
    except ShapeError as e:
        return "shape-error" if e.line >= 1 and str(e).startswith("fuzz.shape:") and ": error: " in str(e) \
            else "unlocated"
    return "ok"


def run_header(body: str) -> str:
    """The target header on ``; somass-target: <body>``; an accepted header must also suit the scorer.

    ``ok``, ``header-error`` (located), ``scorer-refused`` (a named TargetError), or ``unlocated``.
    """
    from somass.lang.target import HeaderError, read_target_header
    from sim.score import Target, TargetError
    from somass.geometry import Transform

    try:
        data, _ = read_target_header("CALL sinit()\n; somass-target: " + body + "\n", "fuzz.txt")
    except HeaderError as e:
        return "header-error" if _LOCATED.match(str(e)) else "unlocated"
    try:
        Target.from_header(data, {"centre": Transform.identity()}, 30.0)
    except TargetError:
        return "scorer-refused"
    return "ok"


# --- cell files (the one cell loader, somass.cellfile) ---------------------------------
@cache
def _sample_cells() -> tuple[str, ...]:
    return tuple(p.read_text(encoding="utf-8") for p in sorted((ROOT / "plans" / "cells").glob("*.toml")))


def random_cell(r: random.Random) -> str:
    """One fuzzed cell file: the bundled cells with values, keys and lines changed."""
    lines = r.choice(_sample_cells()).splitlines()
    for _ in range(r.randrange(1, 6)):
        if not lines:
            lines = [""]
        i = r.randrange(len(lines))
        op = r.randrange(5)
        if op == 0:
            lines[i] = re.sub(r"-?\d+(\.\d+)?", lambda m: r.choice(
                ["nan", "inf", "-inf", "1e308", "1e9", "0", "-1", "100.0", "9" * r.choice([20, 4301]), m.group()]),
                lines[i])
        elif op == 1:
            del lines[i]
        elif op == 2:
            lines.insert(i, r.choice(["[physics]", "step = 1e9", "[tolerance]", "cube = 100.0", "x = " + "[" * 500,
                                      "[locations]", "centre = [0, 0, 0, inf]", "= 1", "[[a]]", "k = 'v'"]))
        elif op == 3 and lines[i]:
            j = r.randrange(len(lines[i]))
            lines[i] = lines[i][:j] + r.choice("[]{}=\"',.#\n-") + lines[i][j + 1:]
        else:
            lines.insert(i, lines[r.randrange(len(lines))])
    return "\n".join(lines) + "\n"


def run_cell(text: str) -> str:
    """The cell loader on *text*: ``ok``, ``cell-error`` (located), or ``unlocated``."""
    from somass.cellfile import CellFileError, parse_cell

    try:
        parse_cell(text, "fuzz.toml")
    except CellFileError as e:
        return "cell-error" if str(e).startswith("fuzz.toml:") and ": error: " in str(e) else "unlocated"
    return "ok"
