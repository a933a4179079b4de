"""The typed outcome of a run: what ``somass run --json`` prints, as frozen values (thesis §4.1.4).

:meth:`RunReport.to_json` gives exactly the summary ``somass run --json``
has always printed (the same keys and values), and a ``measures`` key only
on a cell that measures more than the score (chapter 6's: the gap before
release, §6.9); the command formats the rest of its output from the same
fields.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

#: Places the summary's times are rounded to (ms), as ``somass run --json`` always printed them.
TIME_DIGITS = 3


@dataclass(frozen=True)
class PartScore:
    """Where one part ended against the target (truth, read by the simulator's scorer, for the user)."""

    name: str
    piece: str
    position_error_mm: float
    yaw_error_deg: float
    in_place: bool
    cells: tuple[tuple[int, ...], ...]

    def to_json(self) -> dict:
        return {"position_error_mm": self.position_error_mm, "yaw_error_deg": self.yaw_error_deg,
                "in_place": self.in_place, "cells": [list(c) for c in self.cells]}


@dataclass(frozen=True)
class Event:
    """A world event the user should hear of (a part toppled)."""

    time_s: float
    kind: str
    part: str
    where: tuple[float, ...]
    detail: str

    def to_json(self) -> dict:
        return {"time_s": self.time_s, "kind": self.kind, "part": self.part, "where": list(self.where),
                "detail": self.detail}


@dataclass(frozen=True)
class RunReport:
    """A finished run: the plan, the outcome, the score when there was a target.

    ``scored`` says whether there was a target; ``ok`` is the exit status's
    meaning (verified, or ran without error when there is nothing to score).
    """

    plan: str
    seed: int
    yaw_reading: str
    disturbance: tuple[float, float] | None
    sim_time: float                  #: seconds of simulated time the plan took (unrounded)
    wall_time: float                 #: seconds of wall time (unrounded)
    lines_executed: int
    failed_line: int | None
    error: str | None
    events: tuple[Event, ...]
    scored: bool
    verified: bool
    parts: tuple[PartScore, ...]
    reasons: tuple[str, ...] | None
    ok: bool
    #: truth measured during the run beyond the score, for the user (chapter 6's cell: the gaps before release,
    #: ``gap_before_release_mm`` and ``gap_at_visual_stop_mm``, §6.9); empty elsewhere
    measures: tuple[tuple[str, float | None], ...] = ()

    def to_json(self) -> dict[str, Any]:
        """The ``somass run --json`` summary (print it with ``sort_keys=True``)."""
        out: dict[str, Any] = {"plan": self.plan, "seed": self.seed, "yaw_reading": self.yaw_reading,
                               "disturbance": list(self.disturbance) if self.disturbance is not None else None,
                               "sim_time_s": round(self.sim_time, TIME_DIGITS),
                               "wall_time_s": round(self.wall_time, TIME_DIGITS),
                               "lines_executed": self.lines_executed, "failed_line": self.failed_line,
                               "error": self.error, "events": [e.to_json() for e in self.events],
                               "verified": self.verified, "parts": {p.name: p.to_json() for p in self.parts},
                               "ok": self.ok}
        if self.scored:
            out["reasons"] = list(self.reasons or ())
        if self.measures:
            out["measures"] = dict(self.measures)
        return out
