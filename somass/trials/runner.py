"""One trial: ``somass run PLAN --seed K --json``'s result, computed without printing (§4.1.4).

The one place the trials machinery touches the run pipeline, so a trial is
exactly a run: the same preparation and plan check, the same session, the
same scoring, the same JSON summary (:func:`somass.run.run_trial`).  The
session factory is handed in by the composition root (it builds the
simulated cell, faults and all), never imported here.
"""
from __future__ import annotations

from typing import Any, Callable


def run_one(spec: dict, seed: int, open_session: Callable[..., Any]) -> dict:
    """The JSON summary of one run of *spec*'s plan with *seed* (raises the run's RunError for bad input)."""
    from somass.run import run_trial

    dist = spec.get("disturbance")
    faults = tuple(spec.get("faults") or ()) or None
    return run_trial(spec["plan"], open_session, cell=spec.get("cell"), shape=spec.get("shape"), seed=int(seed),
                     disturbance=tuple(dist) if dist else None, faults=faults, yaw=spec.get("yaw", "auto"))
