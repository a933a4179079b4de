"""Executing a plan, statement by statement (DESIGN §4, §7; thesis §4.1.3, §7.2).

An explicit walk of the AST.  Each ``CALL`` is dispatched through the module
registry with evaluated arguments; written parameters (``out``/``inout``)
are passed *by reference* as :class:`~somass.registry.Ref` objects bound to
the plan's variable, so ``zpcalc(centre, b4.put, …)`` defines ``b4.put`` and
``reach(b4.get)`` may update ``b4.get`` (§7.3).  Everything else is passed
by value.

The first module that fails stops the plan: a :class:`PlanFailure` carries
the plan's file and line, the module's name and its message.  Every call is
recorded in :attr:`Interpreter.trace` (module, JSON-able arguments, result,
simulated time) for a later writer to put in a JSONL file.

The interpreter sees only a :class:`~somass.context.Context` and a symbol
table: it never imports the simulator (thesis §3.3).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from somass.context import Context
from somass.lang import ast
from somass.lang.errors import Span
from somass.lang.evaluate import EvalError, evaluate, truth
from somass.geometry import Transform
from somass.registry import ModuleFailure, Ref, Registry, default_registry


class PlanFailure(Exception):
    """The plan stopped at *line*: module *module* (empty for an expression error) said *message*."""

    def __init__(self, path: str, line: int, module: str, message: str, col: int = 1):
        self.path, self.line, self.col, self.module, self.message = path, line, col, module, message
        who = f"{module}: " if module else ""
        super().__init__(f"{path}:{line}:{col}: {who}{message}")


def jsonable(v: Any) -> Any:
    """A JSON-able copy of a plan value: a transformation is ``{"xyzyaw": [x, y, z, yaw], "matrix": 4x4}``."""
    if isinstance(v, Transform):
        x, y, z = v.position
        return {"xyzyaw": [x, y, z, v.yaw], "matrix": [[float(c) for c in row] for row in v.matrix]}
    if isinstance(v, Ref):
        return jsonable(v.get()) if v.name else None
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return v
    if isinstance(v, (int, float)):
        return float(v) if math.isfinite(v) else str(v)
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    if isinstance(v, Mapping):
        return {str(k): jsonable(x) for k, x in v.items()}
    return repr(v)


@dataclass
class TraceRecord:
    """One executed CALL."""

    line: int
    module: str
    args: list
    result: Any
    sim_time: float | None
    written: dict = field(default_factory=dict)
    sim_end: float | None = None  #: the simulated time when the module returned

    def as_dict(self) -> dict:
        return {"line": self.line, "module": self.module, "args": self.args, "result": self.result,
                "sim_time": self.sim_time, "sim_end": self.sim_end, "written": self.written}


class Interpreter:
    """Runs one parsed (and checked) plan against a context's devices."""

    def __init__(self, ctx: Context, symbols: Mapping[str, Any] | None = None, registry: Registry | None = None,
                 on_line: Callable[[ast.Stmt, float | None], None] | None = None, max_steps: int = 1_000_000):
        self.ctx = ctx
        self.registry = registry if registry is not None else default_registry()
        seed = dict(ctx.cell.locations) if symbols is None else {}
        seed.update(ctx.cell.constants if symbols is None else {})
        seed.update(symbols or {})
        self.vars: dict[str, Any] = {k.lower(): v for k, v in seed.items()}
        self.on_line = on_line
        self.max_steps = max_steps
        self.trace: list[TraceRecord] = []
        self.path = "<plan>"
        self._steps = 0

    # --- time -----------------------------------------------------------------
    def now(self) -> float | None:
        clock = getattr(self.ctx.cell, "clock", None)
        try:
            return float(clock.now) if clock is not None else None
        except Exception:  # a clock that cannot tell the time does not stop the plan
            return None

    # --- variables --------------------------------------------------------------
    def _lookup(self, name: str, span: Span):
        try:
            return self.vars[name.lower()]
        except KeyError:
            raise EvalError(span, f"undefined name '{name}'") from None

    def _ref(self, name: str) -> Ref:
        key = name.lower()

        def get():
            if key not in self.vars:
                raise ModuleFailure("interpreter", f"'{name}' has no value yet")
            return self.vars[key]

        def set_(value):
            if not isinstance(value, (Transform, int, float)) or isinstance(value, bool):
                raise ModuleFailure("interpreter", f"a module wrote {type(value).__name__} into '{name}'")
            self.vars[key] = value

        return Ref(name, get, set_)

    # --- execution --------------------------------------------------------------
    def run(self, program: ast.Program) -> list[TraceRecord]:
        """Execute the plan; returns the trace.  Raises :class:`PlanFailure` at the first failure."""
        self.path = program.path
        for p in program.params:
            if p.name.lower() not in self.vars:
                raise PlanFailure(self.path, p.span.line, "", f"program parameter '{p.name}' has no value", p.span.col)
        self.block(program.body)
        return self.trace

    def _fail_eval(self, e: EvalError) -> PlanFailure:
        return PlanFailure(self.path, e.span.line, "", e.message, e.span.col)

    def evaluate(self, e):
        try:
            return evaluate(e, self._lookup)
        except EvalError as err:
            raise self._fail_eval(err) from None

    def _tick(self, s) -> None:
        self._steps += 1
        if self._steps > self.max_steps:
            raise PlanFailure(self.path, s.span.line, "", f"more than {self.max_steps} statements executed "
                                                          "(an endless loop?)", s.span.col)
        if self.on_line is not None:
            self.on_line(s, self.now())

    def block(self, body) -> None:
        for s in body:
            self.stmt(s)

    def stmt(self, s) -> None:
        if isinstance(s, ast.Call):
            self._tick(s)
            self.call(s)
        elif isinstance(s, ast.Assign):
            self._tick(s)
            self.vars[s.target.name.lower()] = self.evaluate(s.value)
        elif isinstance(s, ast.If):
            self._tick(s)
            if self._truth(s.cond):
                self.block(s.then)
            else:
                self.block(s.orelse)
        elif isinstance(s, ast.While):
            while True:
                self._tick(s)
                if not self._truth(s.cond):
                    break
                self.block(s.body)
        elif isinstance(s, ast.For):
            self._tick(s)
            start, stop = self._real(s.start), self._real(s.stop)
            step = self._real(s.step) if s.step is not None else 1.0
            if step == 0:
                raise PlanFailure(self.path, s.span.line, "", "FOR step is zero", s.span.col)
            i = start
            while (i <= stop) if step > 0 else (i >= stop):
                self.vars[s.var.name.lower()] = i
                self.block(s.body)
                i += step
                self._tick(s)
        else:
            raise AssertionError(f"unknown statement {type(s).__name__}")

    def _real(self, e) -> float:
        v = self.evaluate(e)
        if isinstance(v, Transform):
            raise PlanFailure(self.path, e.span.line, "", "a number is needed, not a transformation", e.span.col)
        return float(v)

    def _truth(self, c) -> bool:
        try:
            return truth(evaluate(c, self._lookup), c.span)
        except EvalError as err:
            raise self._fail_eval(err) from None

    def call(self, c: ast.Call) -> None:
        reg = self.registry.lookup(c.name)
        if reg is None:
            raise PlanFailure(self.path, c.span.line, "", self.registry.unknown_message(c.name), c.name_span.col)
        spec = reg.spec
        if len(c.args) != len(spec.params):
            raise PlanFailure(self.path, c.span.line, spec.name,
                              f"takes {len(spec.params)} arguments, {len(c.args)} given", c.span.col)
        args: list[Any] = []
        for p, a in zip(spec.params, c.args):
            if p.written:
                if not isinstance(a, ast.Var):
                    raise PlanFailure(self.path, a.span.line, spec.name,
                                      f"parameter '{p.name}' is written; it needs a variable", a.span.col)
                args.append(self._ref(a.name))
            else:
                args.append(self.evaluate(a))
        shown = [jsonable(a) if not isinstance(a, Ref) else
                 {"ref": a.name, "value": jsonable(self.vars.get(a.name.lower()))} for a in args]
        t0 = self.now()
        try:
            result = reg.impl(self.ctx, *args)
        except ModuleFailure as f:
            self._record(c, spec.name, shown, {"failed": f.reason}, t0, args)
            raise PlanFailure(self.path, c.span.line, f.module, f.reason, c.span.col) from f
        except Exception as exc:  # any other error inside a module stops the plan, named
            msg = f"{type(exc).__name__}: {exc}"
            self._record(c, spec.name, shown, {"failed": msg}, t0, args)
            raise PlanFailure(self.path, c.span.line, spec.name, msg, c.span.col) from exc
        self._record(c, spec.name, shown, jsonable(result), t0, args)

    def _record(self, c: ast.Call, module: str, shown: list, result: Any, t0: float | None, args: list) -> None:
        written = {a.name: jsonable(self.vars.get(a.name.lower())) for a in args if isinstance(a, Ref)}
        self.trace.append(TraceRecord(c.span.line, module, shown, result, t0, written, self.now()))


def run_plan(program: ast.Program, ctx: Context, symbols: Mapping[str, Any] | None = None,
             registry: Registry | None = None,
             on_line: Callable[[ast.Stmt, float | None], None] | None = None) -> list[TraceRecord]:
    """Run *program* and return its trace (raises :class:`PlanFailure` at the first failure)."""
    return Interpreter(ctx, symbols, registry, on_line).run(program)
