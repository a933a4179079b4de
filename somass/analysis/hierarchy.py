"""The hierarchy of modules and its levels, from the registry's ``uses`` (thesis §7.7, figure 7-5, appendix A.3).

"By looking at the code in the system, we can construct the hierarchy of
modules" (§7.7).  Here the code's sub-calls are the specifications' ``uses``
(the conformance tests keep ``uses`` equal to what each module calls through
``ctx.call``).  A module is *ground* when it contains no other module; its
level is 0, and any other module's is one more than its highest child's
(figure 7-5).  A program's hierarchy lists each non-ground module it
reaches once, with its children, in the order appendix A.3 prints them:
depth first from the modules the plan calls.
"""
from __future__ import annotations

from dataclasses import dataclass

from somass.registry import Registry


class CycleError(ValueError):
    """Modules that use each other in a ring have no level; the lint names the ring."""


def children(registry: Registry) -> dict[str, tuple[str, ...]]:
    """module → the registered modules it uses, in the order its spec lists them."""
    return {s.name: tuple(u for u in s.uses if u in registry) for s in registry}


def cycles(registry: Registry) -> list[tuple[str, ...]]:
    """Every ring of ``uses`` (each once, starting at its first name alphabetically)."""
    kids = children(registry)
    found: set[tuple[str, ...]] = set()

    def visit(path: list[str]) -> None:
        for c in kids.get(path[-1], ()):
            if c in path:
                ring = path[path.index(c):]
                k = ring.index(min(ring))
                found.add(tuple(ring[k:] + ring[:k]))
            elif len(path) < len(kids):
                visit(path + [c])

    for name in kids:
        visit([name])
    return sorted(found)


def levels(registry: Registry) -> dict[str, int]:
    """Figure 7-5's levels: ground 0, otherwise one more than the highest child.  Raises :class:`CycleError`."""
    kids = children(registry)
    memo: dict[str, int] = {}
    active: set[str] = set()

    def level(n: str) -> int:
        if n in memo:
            return memo[n]
        if n in active:
            raise CycleError(f"the modules' uses form a ring through '{n}'")
        active.add(n)
        memo[n] = 0 if not kids[n] else 1 + max(level(c) for c in kids[n])
        active.discard(n)
        return memo[n]

    for n in kids:
        level(n)
    return dict(sorted(memo.items()))


def reachable(registry: Registry, roots) -> list[str]:
    """Every module reached from *roots* through ``uses``, depth first (the roots first)."""
    kids = children(registry)
    seen: list[str] = []

    def visit(n: str) -> None:
        if n in seen or n not in kids:
            return
        seen.append(n)
        for c in kids[n]:
            visit(c)

    for r in roots:
        visit(r)
    return seen


def program_hierarchy(registry: Registry, roots) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """Appendix A.3's table for a program: each non-ground module reached from *roots*, with its children."""
    kids = children(registry)
    return tuple((n, kids[n]) for n in reachable(registry, roots) if kids[n])


@dataclass(frozen=True)
class EdgeComparison:
    """One parent → child edge of A.3 or of ours, and how the two relate."""

    parent: str
    child: str
    status: str     #: "both", "indirect" (ours reaches it through another module), "thesis only", "ours only"
    via: str = ""   #: for "indirect", the module ours reaches it through


def compare(registry: Registry, thesis: tuple[tuple[str, tuple[str, ...]], ...]) -> tuple[EdgeComparison, ...]:
    """A.3's edges against ours, for the modules we have (both ends registered), and our edges it lacks."""
    kids = children(registry)
    out: list[EdgeComparison] = []
    theirs = {(p, c) for p, cs in thesis for c in cs}
    for p, cs in thesis:
        for c in cs:
            if p not in kids or c not in kids:
                continue
            if c in kids[p]:
                out.append(EdgeComparison(p, c, "both"))
                continue
            via = next((k for k in kids[p] if c in reachable(registry, [k])), "")
            out.append(EdgeComparison(p, c, "indirect" if via else "thesis only", via))
    for p, _ in thesis:
        for c in kids.get(p, ()):
            if (p, c) not in theirs:
                out.append(EdgeComparison(p, c, "ours only"))
    return tuple(out)
