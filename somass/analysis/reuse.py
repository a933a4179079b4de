"""Reuse across families: modules used unchanged, modified, or new (thesis §3.6.2, §7.6).

"Some modules from one experiment are used in another experiment without
change: ``calibrate``, ``pick``, etc.  Some are modified:
``hand-move-down-stereo``, ``hand-move-above-approximate``" (§7.6).  Ours
is read from the registry: a module of one family that a module of another
family uses is reused unchanged there; a module whose name is another's
with a qualifier added is a modified version of it (§7.1: "a long name
usually indicates that it is similar to another module but with extra
qualifications", ``hand-move-above`` and ``hand-move-above-stereo``); every
other module is new in its family.  A qualifier is one of the thesis's
(:data:`QUALIFIERS`): ``hand-move-above`` is not a ``hand-move`` qualified,
but a motion with an object of its own.
"""
from __future__ import annotations

from dataclasses import dataclass

from somass.registry import Registry

#: The qualifiers the thesis adds to a name to make a variant (appendix A; §7.6 and hand-move-track-improve).
QUALIFIERS = ("stereo", "improve", "approximate", "precise", "slowly", "with-block", "half-stereo")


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
        base = next((s.name[:-len(q) - 1] for q in QUALIFIERS
                     if s.name.endswith("-" + q) and s.name[:-len(q) - 1] in specs), "")
        if s.name in users:
            out.append(ReuseRow(s.name, s.family, "reused unchanged",
                                "by " + ", ".join(sorted(users[s.name])) + " modules"))
        elif base:
            out.append(ReuseRow(s.name, s.family, "modified", f"a variant of {base}"))
        else:
            out.append(ReuseRow(s.name, s.family, "new", ""))
    return tuple(out)
