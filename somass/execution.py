"""Running a checked plan on a cell's devices: the library behind ``somass run`` (issue 5; thesis §4.1.3, §7.2).

This side of the seam knows plans, the interpreter and the devices, never the
simulator: ``somass/cli.py`` builds the cell and scores the result, and hands
this module only a :class:`somass.devices.Cell`.

Two readings of a plan's yaws (docs/module-arguments.md):

* **right-handed** — the shared :class:`~somass.geometry.Transform`:
  ``RZ(a)`` turns the hand anticlockwise seen from above.  The somass planner
  writes its plans this way, and marks them with a ``; somass-target:``
  header.
* **V+** — a VAL-II/V+ hand location's z axis points down, so ``RZ(a)`` turns
  the hand clockwise seen from above.  The thesis's own plans (plan56,
  figure 4-5) were written for that controller, and build the chair only when
  read so (``tests/test_planner_plan56.py``).  Reading a plan the V+ way
  negates the angle of every ``RZ`` in it before it runs.

``auto`` reads a plan with a ``; somass-target:`` header right-handed and any
other plan the V+ way.
"""
from __future__ import annotations

import dataclasses
import json
import math
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from somass.devices import Cell
from somass.lang import ast

HEADER = re.compile(r"^\s*;\s*somass-target:\s*(.*)$", re.IGNORECASE)
READINGS = ("auto", "right", "vplus")


class HeaderError(ValueError):
    """A ``; somass-target:`` header that is not a JSON object; names the line."""


def read_target_header(text: str, path: str = "<plan>") -> tuple[dict | None, int | None]:
    """The plan's target header (``; somass-target: {...}``) and its line, or (None, None)."""
    for n, line in enumerate(text.splitlines(), start=1):
        m = HEADER.match(line)
        if m:
            try:
                data = json.loads(m.group(1))
            except json.JSONDecodeError as exc:
                raise HeaderError(f"{path}:{n}:{exc.colno + m.start(1)}: error: the somass-target header "
                                  f"is not valid JSON ({exc.msg})") from None
            if not isinstance(data, dict):
                raise HeaderError(f"{path}:{n}:1: error: the somass-target header must be a JSON object")
            return data, n
    return None, None


def yaw_reading(choice: str, has_header: bool) -> str:
    """Which reading a plan gets: *choice* unless it is ``auto``."""
    if choice not in READINGS:
        raise ValueError(f"unknown yaw reading {choice!r} (one of {', '.join(READINGS)})")
    if choice != "auto":
        return choice
    return "right" if has_header else "vplus"


def _negate_rz(node: Any) -> Any:
    if isinstance(node, tuple):
        return tuple(_negate_rz(n) for n in node)
    if not dataclasses.is_dataclass(node) or isinstance(node, type):
        return node
    if isinstance(node, ast.Func) and node.name.upper() == "RZ" and len(node.args) == 1:
        arg = _negate_rz(node.args[0])
        return dataclasses.replace(node, args=(ast.Unary("-", arg, arg.span),))
    changes = {}
    for f in dataclasses.fields(node):
        v = getattr(node, f.name)
        nv = _negate_rz(v)
        if nv is not v:
            changes[f.name] = nv
    return dataclasses.replace(node, **changes) if changes else node


def read_vplus(program: ast.Program) -> ast.Program:
    """The plan read the V+ way: every ``RZ(a)`` becomes ``RZ(-(a))`` (spans unchanged)."""
    return _negate_rz(program)


def resolve_plan(name: str, cwd: Path | None = None) -> Path | None:
    """*name* as a path, else a bundled example plan (``plan56`` → ``plans/plan56.txt``)."""
    from somass.lang.locate import bundled_plans_dir, plans_dir

    p = Path(name)
    if p.is_file():
        return p
    roots = [plans_dir(cwd)]
    b = bundled_plans_dir()
    if b is not None:
        roots.append(b)
    for root in roots:
        for cand in (root / name, root / f"{name}.txt"):
            if cand.is_file():
                return cand
    return None


def resolve_shape(name: str) -> str:
    """*name* as a path, else a bundled figure (``chair`` → ``plans/shapes/chair.shape``)."""
    from somass.lang.locate import bundled_plans_dir, plans_dir

    if Path(name).is_file():
        return name
    for root in (plans_dir(), bundled_plans_dir()):
        if root is None:
            continue
        for cand in (root / "shapes" / name, root / "shapes" / f"{name}.shape"):
            if cand.is_file():
                return str(cand)
    return name


@dataclass
class Execution:
    """What running a plan did: the executed lines, the trace, the failure if any, the times."""

    lines: list[dict] = field(default_factory=list)
    trace: list = field(default_factory=list)
    failure: Any = None          #: a somass.interpreter.PlanFailure, or None
    sim_time: float = 0.0
    wall_time: float = 0.0


def execute(program: ast.Program, cell: Cell, source_lines: list[str],
            on_line: Callable[[dict], None] | None = None, log: Callable[[str], None] | None = None) -> Execution:
    """Run *program* on *cell*'s devices; ``on_line`` gets one dict per executed plan line."""
    from somass.context import Context
    from somass.interpreter import Interpreter, PlanFailure

    ex = Execution()
    t0 = time.perf_counter()
    clock = cell.clock
    s0 = float(clock.now)

    def line(stmt, now):
        n = stmt.span.line
        rec = {"line": n, "sim_time_s": (float(now) - s0) if now is not None else None,
               "wall_time_s": time.perf_counter() - t0,
               "text": source_lines[n - 1].strip() if 0 < n <= len(source_lines) else ""}
        ex.lines.append(rec)
        if on_line is not None:
            on_line(rec)

    ctx = Context(cell, log=log or (lambda msg: None))
    it = Interpreter(ctx, on_line=line)
    try:
        it.run(program)
    except PlanFailure as f:
        ex.failure = f
    ex.trace = it.trace
    ex.sim_time = float(clock.now) - s0
    ex.wall_time = time.perf_counter() - t0
    return ex


class RunError(ValueError):
    """Bad input to a run (no such plan, a plan that fails the check, a bad cell or shape)."""


def _table(score: dict, pieces: dict[str, str]) -> list[str]:
    rows = [f"{'part':5} {'piece':6} {'in place':8} {'error mm':>9} {'yaw deg':>8}  cells"]
    for name, p in sorted(score["parts"].items()):
        rows.append(f"{name:5} {pieces.get(name, ''):6} {'yes' if p['in_place'] else 'NO':8} "
                    f"{p['position_error_mm']:9.2f} {p['yaw_error_deg']:8.2f}  "
                    f"{' '.join('(' + ','.join(str(v) for v in c) + ')' for c in p['cells'])}")
    return rows


def run_plan_file(plan: str, open_session: Callable[..., Any], *, cell: str | None = None, seed: int = 0,
                  shape: str | None = None, trace: str | None = None, frames: str | None = None,
                  video: str | None = None, fps: float = 5.0, yaw: str = "auto",
                  disturbance: tuple[float, float] | None = None,
                  echo: Callable[[str], None] = print) -> dict:
    """Check *plan*, run it in a session opened by *open_session*, score it; returns the JSON summary.

    *disturbance* ``(± mm, ± degrees)`` overrides the cell's ``[disturbance]``
    ranges (the issue's ±30 mm / ±40° runs).  Raises :class:`RunError` for bad
    input, before anything moves.
    """
    import os
    import tempfile

    from somass.lang.cellnames import default_cell_path, load_cell_names
    from somass.lang.check import check_program
    from somass.lang.errors import PlanError
    from somass.lang.parser import parse, split_lines
    from somass.lang.source import read_plan
    from somass.registry import default_registry

    path = resolve_plan(plan)
    if path is None:
        raise RunError(f"{plan}: error: no such plan (neither a file nor a bundled example plan)")
    try:
        names = load_cell_names(cell if cell else default_cell_path())
        text = read_plan(path)
        program = parse(text, str(path))
        lines = split_lines(text)
        diags = check_program(program, lines, default_registry(), names)
    except PlanError as e:
        raise RunError(str(e)) from None
    if diags:
        raise RunError("\n".join(d.format() for d in diags))
    try:
        header, _ = read_target_header(text, str(path))
    except HeaderError as exc:
        raise RunError(str(exc)) from None
    shape_cells = None
    if shape:
        from somass.planner.shape import ShapeError, load_shape

        try:
            shape_cells = load_shape(resolve_shape(shape)).cells
        except ShapeError as exc:
            raise RunError(str(exc)) from None
    if trace:
        tdir = Path(trace).resolve().parent
        if not tdir.is_dir():
            raise RunError(f"{trace}: error: no such directory")
    reading = yaw_reading(yaw, header is not None)
    if reading == "vplus":
        program = read_vplus(program)
    if disturbance is not None:
        xy, dyaw = (float(v) for v in disturbance)
        if not (math.isfinite(xy) and math.isfinite(dyaw) and xy >= 0 and dyaw >= 0):
            raise RunError(f"--disturbance {xy:g},{dyaw:g}: error: the ranges must be finite numbers >= 0")
        disturbance = (xy, dyaw)
    extra = {} if disturbance is None else {"disturbance": disturbance}
    try:
        session = open_session(cell, seed, header, shape_cells, frames, video, fps, **extra)
    except ValueError as exc:
        raise RunError(str(exc)) from None
    dist = "" if disturbance is None else f", disturbance ±{disturbance[0]:g} mm ±{disturbance[1]:g} deg"
    echo(f"run {path}: cell {cell or 'default'}, seed {seed}{dist}, "
         f"yaw read {'the V+ way' if reading == 'vplus' else 'right-handed'}")
    echo(f"{'line':>4} {'sim s':>8} {'wall s':>7}  statement")

    def show(rec: dict) -> None:
        sim = rec["sim_time_s"]
        echo(f"{rec['line']:4d} {sim if sim is not None else float('nan'):8.2f} {rec['wall_time_s']:7.2f}  {rec['text']}")

    try:
        ex = execute(program, session.devices, lines, on_line=show)
    finally:
        session.close()
    summary: dict[str, Any] = {"plan": str(path), "seed": seed, "yaw_reading": reading,
                               "disturbance": list(disturbance) if disturbance is not None else None,
                               "sim_time_s": round(ex.sim_time, 3), "wall_time_s": round(ex.wall_time, 3),
                               "lines_executed": len(ex.lines), "failed_line": None, "error": None}
    if ex.failure is not None:
        f = ex.failure
        summary["failed_line"] = f.line
        summary["error"] = str(f)
        echo(f"FAILED at {f}")
    sc = session.score()
    topples = [e for e in session.events() if e["kind"] == "topple"]
    summary["events"] = topples
    for e in topples:
        echo(f"event: {e['part']} toppled at {e['time_s']:.2f} s ({e['detail']})")
    if sc is not None:
        for row in _table(sc, session.pieces()):
            echo(row)
        summary["verified"] = bool(sc["verified"]) and ex.failure is None
        summary["parts"] = {k: {"position_error_mm": v["position_error_mm"], "yaw_error_deg": v["yaw_error_deg"],
                                "in_place": v["in_place"], "cells": v["cells"]} for k, v in sc["parts"].items()}
        summary["reasons"] = sc["reasons"]
        if summary["verified"]:
            echo(f"verified: the assembly is the target figure ({len(sc['parts'])} parts in place)")
        else:
            echo("NOT verified: " + "; ".join(sc["reasons"] or ["the plan stopped"]))
        summary["ok"] = summary["verified"]
    else:
        summary["verified"] = False
        summary["parts"] = {}
        summary["ok"] = ex.failure is None
        if ex.failure is None:
            echo("done: the plan ran without error (it has no target to score against)")
    echo(f"sim time {ex.sim_time:.2f} s, wall time {ex.wall_time:.2f} s")
    if trace:
        fd, tmp = tempfile.mkstemp(suffix=".jsonl", dir=str(Path(trace).resolve().parent))
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            for r in ex.trace:
                fh.write(json.dumps(r.as_dict(), sort_keys=True) + "\n")
        os.replace(tmp, trace)
    return summary
