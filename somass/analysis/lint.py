"""A lint of the module catalogue: what §7.1 and §7.7 would object to (thesis §7.1, §7.7, §3.5).

- ``uses`` that name no registered module (the hierarchy would have a hole);
- rings of ``uses`` (a hierarchy has none, §7.7);
- names that break the Noun-Verb-Object convention (§7.1): the agent noun
  (hand, head, camera) may be omitted, but a verb must come first after it.
  The SOMASS modules (Malcolm 1987) predate the convention and keep their
  names, so they are listed, and marked as such;
- modules that no plan analysed and no module calls;
- facts some module requires that no module establishes and the cell does not give.
"""
from __future__ import annotations

from dataclasses import dataclass

from somass.analysis.facts import FACTS
from somass.analysis.hierarchy import cycles
from somass.analysis.thesis import A3, FIG_7_4_MOTIONS, FIG_7_4_NON_GROUND, FIG_7_4_VISUAL
from somass.registry import Registry

#: The agents a name may start with (§7.1).
NOUNS = frozenset({"hand", "head", "camera"})
#: The verbs of the thesis's module names (appendix A) and of ours.
VERBS = frozenset({
    "reach", "find", "get", "take", "subtract", "move", "rotate", "follow", "look", "track", "approach", "pick",
    "put", "stack", "calibrate", "view", "align", "mate", "centre", "zoom", "stop", "face", "feel", "choose",
    "open", "close", "locate", "lift", "lower", "grab", "turn", "sweep", "pat",
})


@dataclass(frozen=True)
class Finding:
    """One lint finding: its rule, the module (or fact) it is about, and why."""

    rule: str
    subject: str
    detail: str


def thesis_names() -> frozenset[str]:
    """Every module name appendix A.3 and figure 7-4 give."""
    named = {x for rows in A3.values() for p, cs in rows for x in (p, *cs)}
    named |= set(FIG_7_4_VISUAL) | set(FIG_7_4_MOTIONS) | {n for ns in FIG_7_4_NON_GROUND.values() for n in ns}
    return frozenset(named)


def naming(name: str, family: str) -> str | None:
    """Why *name* breaks Noun-Verb-Object, or None when it keeps it (saying when the name is the thesis's own)."""
    words = name.split("-")
    rest = words[1:] if words[0] in NOUNS else words
    if not rest:
        why = "a noun alone: no verb"
    elif rest[0] not in VERBS:
        why = f"'{rest[0]}' is not a verb" + (" after the agent" if rest is not words else "")
    else:
        return None
    if family == "somass":
        return why + "; a SOMASS name (Malcolm 1987), older than the convention"
    if name in thesis_names():
        return why + "; the thesis's own name (appendix A)"
    return why


def lint(registry: Registry, called_by_plans=()) -> tuple[Finding, ...]:
    out: list[Finding] = []
    for s in registry:
        for u in s.uses:
            if u not in registry:
                out.append(Finding("unresolved uses", s.name, f"uses '{u}', which is not registered"))
    for ring in cycles(registry):
        out.append(Finding("ring of uses", ring[0], " → ".join(ring + (ring[0],))))
    for s in registry:
        why = naming(s.name, s.family)
        if why:
            out.append(Finding("Noun-Verb-Object", s.name, why))
    called = {u for s in registry for u in s.uses} | set(called_by_plans)
    for s in registry:
        if s.name not in called:
            out.append(Finding("never called", s.name, "no analysed plan and no module calls it"))
    ensured = {f.name for s in registry for f in s.facts("ensures")}
    given = {f.name for f in FACTS if f.given}
    for s in registry:
        for f in s.facts("requires"):
            if f.name not in ensured and f.name not in given:
                out.append(Finding("unestablished fact", s.name,
                                   f"requires {f}, which no module establishes and the cell does not give"))
    return tuple(out)
