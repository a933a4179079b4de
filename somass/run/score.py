"""Scoring a run: the session's judgement of the assembly, turned into a :class:`RunReport` (thesis §4.1.4).

The judgement itself reads the truth, so it lives in the simulator; the
composition root supplies it as the :class:`~somass.run.session.Session`'s
``score``, ``events``, ``pieces`` and (chapter 6's cell) ``measures``.  This
module only reads those answers.
"""
from __future__ import annotations

from somass.run.execute import Execution
from somass.run.prepare import PreparedRun
from somass.run.report import Event, PartScore, RunReport
from somass.run.session import Session


def report(prepared: PreparedRun, ex: Execution, session: Session) -> RunReport:
    """The :class:`RunReport` of *ex*, scored by *session* (call before the session is closed or after)."""
    f = ex.failure
    sc = session.score()
    pieces = session.pieces() if sc is not None else {}
    events = tuple(Event(e["time_s"], e["kind"], e["part"], tuple(e["where"]), e["detail"])
                   for e in session.events() if e["kind"] == "topple")
    parts: tuple[PartScore, ...] = ()
    if sc is not None:
        parts = tuple(PartScore(k, pieces.get(k, ""), v["position_error_mm"], v["yaw_error_deg"], v["in_place"],
                                tuple(tuple(c) for c in v["cells"])) for k, v in sc["parts"].items())
        verified = bool(sc["verified"]) and f is None
        ok = verified
    else:
        verified = False
        ok = f is None
    measured = getattr(session, "measures", None)
    measures = tuple(sorted((measured() if measured is not None else {}).items()))
    return RunReport(plan=str(prepared.plan_path), seed=prepared.seed, yaw_reading=prepared.yaw_reading,
                     disturbance=prepared.disturbance, sim_time=ex.sim_time,
                     wall_time=ex.wall_time, lines_executed=ex.lines_executed,
                     failed_line=f.line if f is not None else None, error=str(f) if f is not None else None,
                     events=events, scored=sc is not None, verified=verified, parts=parts,
                     reasons=tuple(sc["reasons"]) if sc is not None else None, ok=ok, measures=measures)
