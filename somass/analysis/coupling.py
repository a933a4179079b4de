"""How a module couples sensing to action, and the sensors it reads (thesis §3.5, §7.3-7.6).

Chapter 7's second dimension: "the coupling between sensing and action in
modules".  SOMASS's modules are *blind* (§4.1.3: sweeps and snaps, the finger
sensor only confirms); ``find-part`` senses once and returns; ``head-follow``
is "a simple look-and-move with a proportional controller" that runs while
the hand moves (§7.3); ``mate-blocks`` "needs a fast feedback loop" that
stops when the gap is gone (§7.5).  A specification states which, and a
closed loop states its rate and its stop condition, so the coupling table of
``somass analyse`` is generated, not written.
"""
from __future__ import annotations

from dataclasses import dataclass

#: The kinds of coupling, with what each means.  The loops (closed loop, tracking) say their rate and stop.
COUPLINGS: dict[str, str] = {
    "blind": "acts without sensing; any sensor read only confirms the result or reports a failure",
    "sense-once": "senses, then acts (or returns) on what it sensed, without looking again",
    "closed-loop": "senses and acts repeatedly, each action from the last sensing, until a stop condition",
    "tracking": "moves as commanded while sensing continuously to keep track of what moves (the sensing "
                "follows the action; it changes the action only when the track is lost)",
    "perception": "senses only and acts on nothing (a visual routine); its caller does the acting",
    "computation": "neither senses nor moves: computes a location for the modules after it",
}

#: The couplings that loop, and so state a rate and a stop condition.
LOOPS = frozenset({"closed-loop", "tracking"})

#: The sensors a module may read, with what each is (docs/architecture.md §5).
SENSORS: dict[str, str] = {
    "camera": "a camera's pictures (the single camera of chapter 4, or one camera of a head)",
    "stereo-cameras": "both cameras of a stereo pair (chapters 5 and 6)",
    "finger-sensor": "the gripper's report of holding and of the jaw's width",
    "z-force": "the force-limited z axis: where a descent was stopped",
    "arm-position": "the arm controller's belief of where the hand is (here(), not the truth)",
}


class CouplingError(ValueError):
    """A coupling or sensor a specification names that is not in the vocabulary, or a loop without its rate."""


@dataclass(frozen=True)
class Coupling:
    """A module's coupling of sensing to action; a closed loop says its rate and when it stops."""

    kind: str
    rate: str = ""   #: how often a closed loop senses and acts (e.g. "each frame, about 10 Hz")
    stop: str = ""   #: when a closed loop stops

    def validate(self) -> None:
        if self.kind not in COUPLINGS:
            raise CouplingError(f"unknown coupling {self.kind!r} (one of {', '.join(COUPLINGS)})")
        if self.kind in LOOPS and not (self.rate.strip() and self.stop.strip()):
            raise CouplingError(f"a {self.kind} coupling states its rate and its stop condition")
        if self.kind not in LOOPS and (self.rate or self.stop):
            raise CouplingError(f"a {self.kind} coupling has no loop: no rate or stop condition")

    def __str__(self) -> str:
        if self.kind in LOOPS:
            return f"{self.kind}, {self.rate}, until {self.stop}"
        return self.kind

    def as_dict(self) -> dict[str, str]:
        return {"kind": self.kind, "rate": self.rate, "stop": self.stop}


def coupling(kind: str, rate: str = "", stop: str = "") -> Coupling:
    """Shorthand used by module files: ``coupling("closed-loop", "each frame", "the hand stops")``."""
    return Coupling(kind, rate, stop)


def check_sensor(name: str) -> None:
    if name not in SENSORS:
        import difflib

        close = difflib.get_close_matches(name, list(SENSORS), n=1)
        raise CouplingError(f"unknown sensor {name!r} (not in somass.analysis.coupling.SENSORS)"
                            + (f"; did you mean '{close[0]}'?" if close else ""))
