"""Executing a checked plan on a cell's devices (thesis §4.1.3, §7.2).

This side of the seam knows plans, the interpreter and the devices, never
the simulator: it is handed a :class:`somass.devices.Cell`.  Nothing here
keeps what a run of a million statements would pile up: each executed line
goes to ``on_line`` and each finished module call to ``on_trace`` as it
happens, and the :class:`Execution` keeps only counts and the failure.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable

from somass.devices import Cell
from somass.lang import ast


@dataclass(frozen=True)
class LineRecord:
    """One executed plan line: its number, the simulated and wall time since the start, its text."""

    line: int
    sim_time_s: float | None
    wall_time_s: float
    text: str

    def as_dict(self) -> dict:
        return {"line": self.line, "sim_time_s": self.sim_time_s, "wall_time_s": self.wall_time_s,
                "text": self.text}


@dataclass(frozen=True)
class Execution:
    """What running a plan did: how many lines ran, the failure if any, the times."""

    lines_executed: int
    failure: Any = None          #: a somass.interpreter.PlanFailure, or None
    sim_time: float = 0.0
    wall_time: float = 0.0
    trace: tuple = ()            #: the top-level trace records, when they were kept (``keep_trace``)


def execute(program: ast.Program, cell: Cell, source_lines: list[str] | tuple[str, ...],
            on_line: Callable[[LineRecord], None] | None = None, log: Callable[[str], None] | None = None,
            on_trace: Callable[[Any], None] | None = None, keep_trace: bool = True) -> Execution:
    """Run *program* on *cell*'s devices.

    ``on_line`` gets a :class:`LineRecord` per executed statement; ``on_trace``
    gets each finished top-level :class:`~somass.interpreter.TraceRecord`.
    With ``keep_trace=False`` the records are not also kept in the result
    (memory stays flat however long the plan runs).
    """
    from somass.context import Context
    from somass.interpreter import Interpreter, PlanFailure

    t0 = time.perf_counter()
    clock = cell.clock
    s0 = float(clock.now)
    count = 0

    def line(stmt, now):
        nonlocal count
        n = stmt.span.line
        count += 1
        if on_line is not None:
            on_line(LineRecord(n, (float(now) - s0) if now is not None else None, time.perf_counter() - t0,
                               source_lines[n - 1].strip() if 0 < n <= len(source_lines) else ""))

    ctx = Context(cell, log=log or (lambda msg: None))
    it = Interpreter(ctx, on_line=line, sink=on_trace, keep_trace=keep_trace)
    failure = None
    try:
        it.run(program)
    except PlanFailure as f:
        failure = f
    return Execution(lines_executed=count, failure=failure, sim_time=float(clock.now) - s0,
                     wall_time=time.perf_counter() - t0, trace=tuple(it.trace) if keep_trace else ())
