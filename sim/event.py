"""What the world did that a run must not hide (docs/architecture.md, "The simulated cell").

A topple, a grasp, a release: the world appends one :class:`Event` per
happening, and the run reports them, so a part that fell over during a regrasp
(half of SOMASS's real failures, thesis §7.2) is never silently absorbed.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Event:
    """Something the world did that a run must not hide (a topple, a grasp, a release)."""

    time: float
    kind: str
    part: str
    where: tuple[float, float, float]
    detail: str = ""
