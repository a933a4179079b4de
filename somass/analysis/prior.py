"""A module's *a priori* knowledge: what it knows without sensing (thesis §3.5, §7.2, §7.3).

"A behavioural module should minimise its reliance on *a priori* knowledge.
The less knowledge it has to use, the less chance of it being affected by
the change in that piece of knowledge" (§3.5).  Chapter 7 names each module's:
the predefined locations of SOMASS (§7.2), the two meeting places of
``meeting`` (§7.3), the height of the hand above the part on which
``hand-approach``'s strategy rests (§7.3), the empirical gains of
``head-follow``.  A specification lists them by kind, so the prior-knowledge
table of ``somass analyse`` is generated.
"""
from __future__ import annotations

from dataclasses import dataclass

#: The kinds of prior knowledge, with what each covers.
PRIOR_KINDS: dict[str, str] = {
    "location": "a predefined location, from the plan or the cell (b4.get, table, the meeting place)",
    "height": "a height or distance of the module's own design (the safe height, h above the part)",
    "size": "a size of the parts or the hand (the cube, the fingers)",
    "speed": "a speed the module moves at, chosen so its sensing keeps up",
    "gain": "an empirically found gain or map estimate",
    "threshold": "a constant a test compares against (a tolerance, a grey level, a number of tries)",
}


class PriorError(ValueError):
    """A prior-knowledge entry of an unknown kind, or without a description."""


@dataclass(frozen=True)
class Prior:
    """One piece of a module's prior knowledge: its kind and what it is."""

    kind: str
    what: str

    def validate(self) -> None:
        if self.kind not in PRIOR_KINDS:
            raise PriorError(f"unknown kind of prior knowledge {self.kind!r} (one of {', '.join(PRIOR_KINDS)})")
        if not isinstance(self.what, str) or not self.what.strip():
            raise PriorError(f"a {self.kind} prior says what it is")

    def __str__(self) -> str:
        return f"{self.kind}: {self.what}"


def prior(kind: str, what: str) -> Prior:
    """Shorthand used by module files: ``prior("height", "the safe height, 200 mm")``."""
    return Prior(kind, what)
