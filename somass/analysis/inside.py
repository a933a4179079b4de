"""Inside a non-ground module: how its children hand each other the world (thesis §7.3).

§7.3 reads ``reach`` child by child: ``meeting`` leaves the camera seeing
the hand, which ``head-follow-hand-to`` needs; its postcondition "is that the
hand is near the part ... with the camera aiming at the part"; "in
``find-part``, the camera is already aiming at the part (as a consequence of
executing ``head-look-down``)".  Here the children are walked in the order
the parent's spec lists them in ``uses`` (for ``reach`` that is the order it
calls them, §7.3), starting from what the parent itself requires.  Facts are
matched by name: inside one module every fact about a location is about the
part the parent works on.
"""
from __future__ import annotations

from dataclasses import dataclass

from somass.registry import Registry

#: The source of a fact the parent's own preconditions give its children.
CALLER = "(its caller)"


@dataclass(frozen=True)
class InsideLink:
    source: str     #: the child that established the fact, or CALLER
    target: str
    fact: str


@dataclass(frozen=True)
class Inside:
    module: str
    links: tuple[InsideLink, ...]
    unmet: tuple[tuple[str, str], ...]      #: (child, fact) that neither the caller nor an earlier child gives


def inside(registry: Registry, name: str) -> Inside:
    spec = registry.spec(name)
    held = {f.name: CALLER for f in spec.facts("requires")}
    links: list[InsideLink] = []
    unmet: list[tuple[str, str]] = []
    for child in (u for u in spec.uses if u in registry):
        c = registry.spec(child)
        for f in c.facts("requires"):
            if f.name in held:
                links.append(InsideLink(held[f.name], child, f.name))
            else:
                unmet.append((child, f.name))
        for f in c.facts("breaks"):
            held.pop(f.name, None)
        for f in c.facts("ensures"):
            held[f.name] = child
    return Inside(name, tuple(links), tuple(unmet))
