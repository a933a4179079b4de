"""Reuse across families: modules used unchanged, modified, or new (thesis §3.6.2, §7.6).

"Some modules from one experiment are used in another experiment without
change: ``calibrate``, ``pick``, etc.  Some are modified:
``hand-move-down-stereo``, ``hand-move-above-approximate``" (§7.6).  Ours
is read from the registry: a module of one family that a module of another
family uses is reused unchanged there; a module whose name is another's
with a qualifier added is a modified version of it (§7.1: "a long name
usually indicates that it is similar to another module but with extra
qualifications"); every other module is new in its family.
"""
from __future__ import annotations

from dataclasses import dataclass

from somass.registry import Registry


@dataclass(frozen=True)
class ReuseRow:
    module: str
    family: str     #: the family it belongs to
    status: str     #: "reused unchanged", "modified" or "new"
    detail: str     #: for reuse, by which families' modules; for a modification, of which module


def reuse(registry: Registry) -> tuple[ReuseRow, ...]:
    specs = {s.name: s for s in registry}
    users: dict[str, set[str]] = {}
    for s in registry:
        for u in s.uses:
            if u in specs and specs[u].family != s.family:
                users.setdefault(u, set()).add(s.family)
    out = []
    for s in registry:
        base = max((n for n in specs if n != s.name and s.name.startswith(n + "-")), key=len, default="")
        if s.name in users:
            out.append(ReuseRow(s.name, s.family, "reused unchanged",
                                "by " + ", ".join(sorted(users[s.name])) + " modules"))
        elif base:
            out.append(ReuseRow(s.name, s.family, "modified", f"a variant of {base}"))
        else:
            out.append(ReuseRow(s.name, s.family, "new", ""))
    return tuple(out)
