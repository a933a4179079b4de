"""The plan's symbol table, seeded from a cell description (DESIGN §4, §6).

Only the *names* and nominal values a plan is written against are read here,
with :mod:`tomllib`: the cell's ``[locations]`` (``centre``, ``table``), each
part's ``[parts.bN].get`` as ``bN.get``, and the constants ``cube``, ``gap``
and ``drop``.  The simulator has its own, complete loader; this one exists so
that ``somass check`` and the interpreter never need ``sim`` (thesis §3.3:
a module knows only the plan's symbolic locations).

``drop`` is a *symbol* (zpcalc's put-down mode, figure 4-5); ``cube`` and
``gap`` are reals in mm.
"""
from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from somass.lang.errors import Diagnostic, PlanError, Span
from somass.geometry import Transform
from somass.registry import Kind

#: Constants a cell file may define, and their kinds.
CONSTANTS: Mapping[str, Kind] = {"cube": Kind.REAL, "gap": Kind.REAL, "drop": Kind.SYMBOL}


@dataclass(frozen=True)
class Symbol:
    """A name known before the plan starts: its kind and nominal value."""

    name: str
    kind: Kind
    value: float | Transform
    origin: str = "cell"


@dataclass(frozen=True)
class CellNames:
    """The names a cell defines for plans."""

    path: str
    symbols: Mapping[str, Symbol] = field(default_factory=dict)

    def __contains__(self, name: str) -> bool:
        return name.lower() in self.symbols

    def get(self, name: str) -> Symbol | None:
        return self.symbols.get(name.lower())

    def values(self) -> dict[str, float | Transform]:
        """name → nominal value, to seed an interpreter's variables."""
        return {n: s.value for n, s in self.symbols.items()}

    def kinds(self) -> dict[str, Kind]:
        return {n: s.kind for n, s in self.symbols.items()}


def _bad(path: str, field_name: str, msg: str) -> PlanError:
    return PlanError([Diagnostic(path, Span.at(1, 1), f"field '{field_name}': {msg}")])


def _location(path: str, name: str, v) -> Transform:
    if (not isinstance(v, list) or len(v) not in (3, 4)
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
        raise _bad(path, name, "a location is [x, y, z] or [x, y, z, yaw] (mm, degrees)")
    x, y, z, *rest = (float(a) for a in v)
    return Transform.xyz_rz(x, y, z, rest[0] if rest else 0.0)


def names_from_toml(data: Mapping, path: str = "<cell>") -> CellNames:
    """Build the symbol table from a parsed cell TOML, reporting a bad field by its dotted name."""
    syms: dict[str, Symbol] = {}
    for cname, kind in CONSTANTS.items():
        if cname in data:
            v = data[cname]
            if not isinstance(v, (int, float)) or isinstance(v, bool):
                raise _bad(path, cname, f"must be a number, not {type(v).__name__}")
            syms[cname] = Symbol(cname, kind, float(v))
    locs = data.get("locations", {})
    if not isinstance(locs, dict):
        raise _bad(path, "locations", "must be a table of name = [x, y, z, yaw]")
    for lname, v in locs.items():
        syms[lname.lower()] = Symbol(lname.lower(), Kind.TRANSFORM, _location(path, f"locations.{lname}", v))
    parts = data.get("parts", {})
    if not isinstance(parts, dict):
        raise _bad(path, "parts", "must be a table of [parts.bN] tables")
    for pname, part in parts.items():
        if not isinstance(part, dict):
            raise _bad(path, f"parts.{pname}", "must be a table")
        if "get" not in part:
            raise _bad(path, f"parts.{pname}.get", "is missing (the part's nominal pick-up location)")
        n = f"{pname.lower()}.get"
        syms[n] = Symbol(n, Kind.TRANSFORM, _location(path, f"parts.{pname}.get", part["get"]))
    return CellNames(path, syms)


def load_cell_names(path: str | Path) -> CellNames:
    """Read a cell TOML file; a missing file or bad TOML is a :class:`PlanError` naming it."""
    p = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise PlanError([Diagnostic(p, Span.at(1, 1), f"cannot read cell file: {e}")]) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        m = re.search(r"\(at line (\d+), column (\d+)\)", str(e))
        line, col = (int(m.group(1)), int(m.group(2))) if m else (1, 1)
        msg = re.sub(r"\s*\(at (line \d+, column \d+|end of document)\)", "", str(e))
        raise PlanError([Diagnostic(p, Span.at(line, col), f"bad TOML: {msg}")]) from None
    return names_from_toml(data, p)


def default_cell_path() -> Path:
    """``plans/cells/default.toml``: from the current folder if there is one, else the bundled copy."""
    from somass.lang.locate import plans_dir

    return plans_dir() / "cells" / "default.toml"
