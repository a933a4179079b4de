"""``somass check``'s world pass: a call whose assumptions nothing before it establishes is a warning (§7.2, §3.5).

The static checker proves a plan well formed; this pass asks whether the
world each call assumes is the world the calls before it leave
(:mod:`somass.analysis.world`).  ``zget(b4.get)`` with no ``zpatget`` or
``reach`` of ``b4.get`` before it is warned of at the ``zget``'s line:
"zget assumes part-at-nominal(b4.get); nothing before line 12 establishes
it".  Warnings leave ``somass check``'s exit code 0; ``--strict`` makes them
errors.  It runs only on a plan the checker found clean.
"""
from __future__ import annotations

from somass.analysis.world import walk
from somass.lang import ast
from somass.lang.errors import Diagnostic
from somass.registry import Registry

WARNING = "warning"


def world_diagnostics(program: ast.Program, lines: list[str], registry: Registry) -> list[Diagnostic]:
    """One warning per unmet precondition, at the call's module name, in source order."""
    out = []
    for m in walk(program, registry).missing:
        span = m.call.span
        source = lines[span.line - 1] if 0 < span.line <= len(lines) else ""
        out.append(Diagnostic(program.path, span, m.message(), source, severity=WARNING))
    return out
