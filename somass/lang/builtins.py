"""The plan language's built-in functions and constants (docs/architecture.md §4; VAL-II / V+).

``RX RY RZ`` build rotations (degrees), ``TRANS(x, y, z)`` a translation (mm),
``SHIFT(loc, dx, dy, dz)`` moves a location in the base frame keeping its
rotation (V+ writes ``SHIFT(loc BY dx, dy, dz)``), ``INVERSE(t)`` inverts a
transformation, and ``NULL`` is the identity.  The checker reads the
signatures; the interpreter calls the implementations.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from somass.geometry import Transform
from somass.registry import Kind


@dataclass(frozen=True)
class Builtin:
    name: str
    params: tuple[Kind, ...]
    result: Kind
    impl: Callable[..., object]
    doc: str


FUNCTIONS: dict[str, Builtin] = {
    b.name: b
    for b in (
        Builtin("RX", (Kind.REAL,), Kind.TRANSFORM, Transform.rx, "rotation about x by a degrees"),
        Builtin("RY", (Kind.REAL,), Kind.TRANSFORM, Transform.ry, "rotation about y by a degrees"),
        Builtin("RZ", (Kind.REAL,), Kind.TRANSFORM, Transform.rz, "rotation about z by a degrees"),
        Builtin("TRANS", (Kind.REAL, Kind.REAL, Kind.REAL), Kind.TRANSFORM, Transform.trans,
                "translation by (x, y, z) mm"),
        Builtin("SHIFT", (Kind.TRANSFORM, Kind.REAL, Kind.REAL, Kind.REAL), Kind.TRANSFORM,
                lambda t, dx, dy, dz: t.shift(dx, dy, dz),
                "loc moved by (dx, dy, dz) mm in the base frame, rotation kept"),
        Builtin("INVERSE", (Kind.TRANSFORM,), Kind.TRANSFORM, lambda t: t.inverse(), "the inverse transformation"),
    )
}

#: Named constants of the language.
CONSTANTS: dict[str, tuple[Kind, object]] = {"NULL": (Kind.TRANSFORM, Transform.identity())}

#: Keywords of the grammar (the lexer reserves them).
KEYWORDS = ("CALL", "SET", "IF", "THEN", "ELSE", "END", "WHILE", "DO", "FOR", "TO", "STEP", "AND", "OR", "NOT")

#: Words a plan cannot use as a variable name.
RESERVED = frozenset(KEYWORDS) | frozenset(FUNCTIONS) | frozenset(CONSTANTS) | {"PROGRAM"}


def function(name: str) -> Builtin | None:
    return FUNCTIONS.get(name.upper())
