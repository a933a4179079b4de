"""A run, from a prepared plan to its report: open the session, execute, score (thesis §4.1.3, §7.2).

The three steps are library functions that never print: progress reaches
the caller through a :class:`Progress` callback, and the result is a frozen
:class:`~somass.run.report.RunReport`.  The session (the cell, its recorder,
its scorer) comes from an :class:`~somass.run.session.OpenSession` that the
composition root supplies (``somass.cli.open_session``), so nothing here
imports the simulator.

:func:`run_trial` is the one-call form for batch runs (``somass trials``): a
plan, cell, figure, seed and disturbance in, the ``somass run --seed K
--json`` summary out.
"""
from __future__ import annotations

import contextlib
import json
from typing import Any, Protocol

from somass.run.errors import RunError
from somass.atomic import OutputError, atomic_open, atomic_path
from somass.run.execute import LineRecord, execute
from somass.run.prepare import PreparedRun, prepare
from somass.run.report import RunReport
from somass.run.score import report
from somass.run.session import OpenSession, Session


class Progress(Protocol):
    """What a run tells its caller while it runs."""

    def started(self, prepared: PreparedRun) -> None:
        """The cell is built and the first line is about to run."""

    def line(self, record: LineRecord) -> None:
        """A plan line was executed."""


def run_prepared(prepared: PreparedRun, open_session: OpenSession, progress: Progress | None = None,
                 faults: Any = None) -> RunReport:
    """Open a session for *prepared*, run the plan in it, and score the result.

    Raises :class:`RunError` when the session cannot be opened (a bad cell
    or target: nothing has moved).  The ``--trace`` file, if asked for, is
    streamed record by record and appears only once the plan has finished
    (atomically: :mod:`somass.atomic`).  *faults*, when given, is passed to
    *open_session* as ``faults=`` untouched.
    """
    try:
        with contextlib.ExitStack() as outputs:
            video = None
            if prepared.video_path is not None:
                video = str(outputs.enter_context(atomic_path(prepared.video_path)))
            session = _open(prepared, open_session, video, faults)
            sink = None
            if prepared.trace_path is not None:
                fh = outputs.enter_context(atomic_open(prepared.trace_path))

                def sink(record: Any) -> None:
                    fh.write(json.dumps(record.as_dict(), sort_keys=True) + "\n")
            if progress is not None:
                progress.started(prepared)
            try:
                ex = execute(prepared.program, session.devices, prepared.source_lines,
                             on_line=progress.line if progress is not None else None, on_trace=sink,
                             keep_trace=False)
            finally:
                session.close()
    except OutputError as exc:
        raise RunError(str(exc)) from None
    return report(prepared, ex, session)


def _open(prepared: PreparedRun, open_session: OpenSession, video: str | None, faults: Any) -> Session:
    extra: dict[str, Any] = {}
    if prepared.disturbance is not None:
        extra["disturbance"] = prepared.disturbance
    if faults is not None:
        extra["faults"] = faults
    try:
        return open_session(str(prepared.cell_path), prepared.seed, prepared.header, prepared.shape_cells,
                            prepared.frames_dir, video, prepared.fps, **extra)
    except ValueError as exc:
        raise RunError(str(exc)) from None


def run_trial(plan: str, open_session: OpenSession, *, cell: str | None = None, shape: str | None = None,
              seed: int = 0, disturbance: tuple[float, float] | None = None, faults: Any = None,
              yaw: str = "auto") -> dict:
    """One seeded run of *plan*, as ``somass run PLAN --seed SEED --json`` would make it; returns its summary.

    The trial-facing API for batch runs (``somass trials``): *plan*, *cell*
    and *shape* are paths or bundled names (:mod:`somass.data`), *seed* the
    run's seed, *disturbance* ``(± mm, ± degrees)`` the cell's override
    (None: the cell's own ranges), *faults* whatever the session opener
    accepts as ``faults=`` (None: not passed).  *open_session* is
    ``somass.cli.open_session``, a module-level function, so it pickles by
    reference into a process pool.

    Returns the same dict ``somass run --seed K --json`` prints (the same
    keys and values; ``wall_time_s`` is the wall time, so it differs from run
    to run).  Raises :class:`RunError` for bad input, before anything moves.
    Prints nothing.
    """
    prepared = prepare(plan, cell=cell, seed=seed, shape=shape, yaw=yaw, disturbance=disturbance)
    return run_prepared(prepared, open_session, faults=faults).to_json()
