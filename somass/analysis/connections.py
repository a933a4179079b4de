"""A plan's connections: calls that share a parameter, and calls that depend on each other through the world (§7.2).

§7.2 reads SOMASS's four-call pick-and-place and finds that "only ``zpatget``
and ``zget`` communicate by a parameter ``b1.get``, the other modules don't
communicate", while ``zget`` "relies on ``zpatget`` ... to put the part in a
predefined location": a dependency through the world.  Both are computed
here.  Calls *share a parameter* when they name the same location and are
calls of different modules; a location named only by calls of one module
(``table`` by every ``zmanip``, ``centre`` by every ``zpcalc``) is a common
predefined location, through which no module tells another anything.
"""
from __future__ import annotations

from dataclasses import dataclass

from somass.analysis.plan import PlanCall
from somass.analysis.world import Walk


@dataclass(frozen=True)
class Use:
    """A call's use of a shared location: which module, where, and whether it reads or writes it."""

    module: str
    line: int
    mode: str


@dataclass(frozen=True)
class Shared:
    """A location named by calls of more than one module (a communication by parameter), or by one module's calls."""

    location: str
    uses: tuple[Use, ...]

    @property
    def modules(self) -> tuple[str, ...]:
        seen: list[str] = []
        for u in self.uses:
            if u.module not in seen:
                seen.append(u.module)
        return tuple(seen)

    @property
    def communicates(self) -> bool:
        return len(self.modules) > 1


def shared(calls: tuple[PlanCall, ...]) -> tuple[Shared, ...]:
    """Every location named by two calls or more, in the order of its first use."""
    by: dict[str, list[Use]] = {}
    for c in calls:
        for a in c.args:
            if a.subject is not None:
                by.setdefault(a.subject, []).append(Use(c.module, c.line, a.mode))
    return tuple(Shared(k, tuple(v)) for k, v in by.items() if len(v) > 1)


@dataclass(frozen=True)
class WorldLink:
    """A precondition of one call established by an earlier one: a dependency through the world."""

    fact: str
    source: str
    source_line: int
    target: str
    target_line: int


def world_links(w: Walk) -> tuple[WorldLink, ...]:
    """The dependencies of a walk on earlier calls (those on the cell's setup are left out)."""
    return tuple(WorldLink(d.fact, d.source.module, d.source.line, d.call.module, d.call.line)
                 for d in w.dependencies if not d.source.given)
