"""Executing a plan, statement by statement (docs/architecture.md §4, §7; thesis §4.1.3, §7.2).

An explicit walk of the AST.  Each ``CALL`` is dispatched through the module
registry with evaluated arguments; written parameters (``out``/``inout``)
are passed *by reference* as :class:`~somass.registry.Ref` objects bound to
the plan's variable, so ``zpcalc(centre, b4.put, …)`` defines ``b4.put`` and
``reach(b4.get)`` may update ``b4.get`` (§7.3).  Everything else is passed
by value.

The first module that fails stops the plan: a :class:`PlanFailure` carries
the plan's file and line, the module's name and its message.  Every call is
recorded (module, JSON-able arguments, result, simulated and wall time), with
the modules it called through ``ctx.call`` nested inside it; each finished
record is handed to a *sink* callback as it is produced (a writer that streams
the trace) and kept in :attr:`Interpreter.trace` unless told not to.

The interpreter sees only a :class:`~somass.context.Context` and a symbol
table: it never imports the simulator (thesis §3.3).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

from somass.context import Context
from somass.lang import ast
from somass.lang.errors import Span
from somass.lang.evaluate import EvalError, evaluate, truth
from somass.lang.limits import argument_problem, written_problem
from somass.geometry import Transform
from somass.registry import Handle, ModuleFailure, ModuleSpec, Ref, Registered, Registry, SpecError, UndeclaredCall, default_registry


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


def brief(v: Any) -> Any:
    """A small JSON-able summary of a value passed between modules (a sub-call's arguments and result).

    Plan values are shown in full (:func:`jsonable`); an image or a vision
    value is shown by its type and shape only, so that a trace of a ``reach``
    stays a few kilobytes rather than a copy of every picture it took.
    """
    if v is None or isinstance(v, (bool, str, int, float, Transform)):
        return jsonable(v)
    if isinstance(v, np.ndarray):
        if v.size <= BRIEF_ITEMS:
            return [jsonable(float(x)) for x in v.ravel()]
        return {"array": list(v.shape), "dtype": str(v.dtype)}
    if isinstance(v, (np.integer, np.floating)):
        return jsonable(float(v))
    if isinstance(v, (list, tuple)) and len(v) <= BRIEF_ITEMS and all(
            isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool) for x in v):
        return [jsonable(float(x)) for x in v]
    return {"value": type(v).__name__}


#: How many numbers a sub-call's argument or result may hold to be shown in full (a point, a move, a window).
BRIEF_ITEMS = 8


@dataclass
class TraceRecord:
    """One executed CALL, or one module call made by another module (nested in its caller's ``calls``)."""

    line: int
    module: str
    args: list
    result: Any
    sim_time: float | None
    written: dict = field(default_factory=dict)
    sim_end: float | None = None  #: the simulated time when the module returned
    calls: list = field(default_factory=list)  #: the modules this one called through the context, in order
    wall_time: float | None = None  #: seconds of wall-clock time the call took (not reproducible: not compared)

    def as_dict(self) -> dict:
        d = {"line": self.line, "module": self.module, "args": self.args, "result": self.result,
             "sim_time": self.sim_time, "sim_end": self.sim_end, "written": self.written,
             "wall_time": self.wall_time}
        if self.calls:
            d["calls"] = [c.as_dict() for c in self.calls]
        return d


#: What the interpreter hands each finished top-level record to (a trace writer that streams).
TraceSink = Callable[[TraceRecord], None]


class Dispatcher:
    """Calls registered modules for one run: checks ``uses``, and records every call, nested.

    The interpreter dispatches each plan ``CALL`` through :meth:`enter`; a
    module reaches another through ``ctx.call``, which comes here too, so a
    sub-call is recorded inside its caller's record with its own simulated
    and wall time (the thesis's hierarchy of modules, §3.5, made visible).
    A module may call only what its specification declares in ``uses``:
    anything else raises :class:`~somass.registry.UndeclaredCall` naming both.
    A call from outside any module (a test, an experiment calling a module
    function directly) is not checked and, with no caller, not kept.

    Each finished top-level record goes to *sink* if one is given, and to
    :attr:`records` if *keep* is true.
    """

    def __init__(self, registry: Registry, now: Callable[[], float | None],
                 sink: TraceSink | None = None, keep: bool = True):
        self.registry, self.now, self.sink, self.keep = registry, now, sink, keep
        self.records: list[TraceRecord] = []
        self._open: list[tuple[ModuleSpec, TraceRecord]] = []

    def enter(self, reg: Registered, ctx: Context, args: list, record: TraceRecord) -> Any:
        """Run *reg* with *args* as the call *record* describes; file the record when it returns or fails."""
        self._open.append((reg.spec, record))
        w0 = time.perf_counter()
        try:
            return reg.impl(ctx, *args)
        finally:
            record.wall_time = time.perf_counter() - w0
            self._open.pop()

    def file(self, record: TraceRecord) -> None:
        """A finished record goes into its caller's record, or out to the sink and the list at the top."""
        if self._open:
            self._open[-1][1].calls.append(record)
            return
        if self.sink is not None:
            self.sink(record)
        if self.keep:
            self.records.append(record)

    def call(self, ctx: Context, name: str, args: tuple) -> Any:
        """``ctx.call(name, *args)``: run module *name* as a sub-call of the module now running."""
        caller = self._open[-1][0] if self._open else None
        reg = self.registry.lookup(name)
        who = caller.name if caller is not None else "ctx.call"
        if reg is None:
            raise SpecError(f"{who}: calls an {self.registry.unknown_message(name)}")
        if caller is not None and reg.spec.name not in caller.uses:
            raise UndeclaredCall(caller.name, reg.spec.name)
        if caller is None:   # from outside any module: run it, so that its own sub-calls are checked, keep nothing
            return self.enter(reg, ctx, list(args), TraceRecord(0, reg.spec.name, [], None, None))
        line = self._open[-1][1].line
        rec = TraceRecord(line, reg.spec.name, [brief(a) for a in args], None, self.now())
        try:
            result = self.enter(reg, ctx, list(args), rec)
        except ModuleFailure as f:
            rec.result, rec.sim_end = {"failed": f.reason}, self.now()
            self.file(rec)
            raise
        except Exception as exc:
            rec.result, rec.sim_end = {"failed": f"{type(exc).__name__}: {exc}"}, self.now()
            self.file(rec)
            raise
        rec.result, rec.sim_end = brief(result), self.now()
        self.file(rec)
        return result


class Interpreter:
    """Runs one parsed (and checked) plan against a context's devices."""

    def __init__(self, ctx: Context, symbols: Mapping[str, Any] | None = None, registry: Registry | None = None,
                 on_line: Callable[[ast.Stmt, float | None], None] | None = None, max_steps: int = 1_000_000,
                 sink: TraceSink | None = None, keep_trace: bool = True):
        self.ctx = ctx
        self.registry = registry if registry is not None else default_registry()
        self.calls = Dispatcher(self.registry, self.now, sink, keep_trace)
        ctx.calls = self.calls
        seed = dict(ctx.cell.locations) if symbols is None else {}
        seed.update(ctx.cell.constants if symbols is None else {})
        seed.update(symbols or {})
        self.vars: dict[str, Any] = {k.lower(): v for k, v in seed.items()}
        self.on_line = on_line
        self.max_steps = max_steps
        self.path = "<plan>"
        self._steps = 0

    @property
    def trace(self) -> list[TraceRecord]:
        """The top-level records so far (empty when the interpreter was told not to keep them)."""
        return self.calls.records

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
            if not isinstance(value, (Transform, int, float, Handle)) or isinstance(value, bool):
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
        # Nothing non-finite or out of any arm's reach crosses into a module (limits, docs/limits.md).
        bad = argument_problem(spec.params, args, c.args)
        if bad is not None:
            raise PlanFailure(self.path, bad[0].span.line, spec.name, bad[1], bad[0].span.col)
        shown = [jsonable(a) if not isinstance(a, Ref) else
                 {"ref": a.name, "value": jsonable(self.vars.get(a.name.lower()))} for a in args]
        record = TraceRecord(c.span.line, spec.name, shown, None, self.now())
        try:
            result = self.calls.enter(reg, self.ctx, args, record)
        except ModuleFailure as f:
            self._file(record, {"failed": f.reason}, args)
            raise PlanFailure(self.path, c.span.line, f.module, f.reason, c.span.col) from f
        except Exception as exc:  # any other error inside a module stops the plan, named
            msg = f"{type(exc).__name__}: {exc}"
            self._file(record, {"failed": msg}, args)
            raise PlanFailure(self.path, c.span.line, spec.name, msg, c.span.col) from exc
        self._file(record, jsonable(result), args)
        wrote = written_problem(args)  # ... nor back out of one into the plan's variables
        if wrote is not None:
            raise PlanFailure(self.path, c.span.line, spec.name, wrote, c.span.col)

    def _file(self, record: TraceRecord, result: Any, args: list) -> None:
        record.result = result
        record.written = {a.name: jsonable(self.vars.get(a.name.lower())) for a in args if isinstance(a, Ref)}
        record.sim_end = self.now()
        self.calls.file(record)


def run_plan(program: ast.Program, ctx: Context, symbols: Mapping[str, Any] | None = None,
             registry: Registry | None = None,
             on_line: Callable[[ast.Stmt, float | None], None] | None = None,
             sink: TraceSink | None = None) -> list[TraceRecord]:
    """Run *program* and return its trace (raises :class:`PlanFailure` at the first failure).

    *sink*, if given, receives each top-level record as soon as its call returns.
    """
    return Interpreter(ctx, symbols, registry, on_line, sink=sink).run(program)
