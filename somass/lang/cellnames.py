"""The plan's symbol table, a view of the nominal cell (docs/architecture.md §4, §6).

The names a plan is written against come from the cell file through the one
loader, :mod:`somass.cellfile`: the cell's ``[locations]`` (``centre``,
``table``), each part's ``[parts.bN].get`` as ``bN.get``, and the constants
``cube``, ``gap`` and ``drop``.  So ``somass check`` and the interpreter see
exactly the cell the simulator builds, and never need ``sim`` (thesis §3.3:
a module knows only the plan's symbolic locations).

``drop`` is a *symbol* (zpcalc's put-down mode, figure 4-5); ``cube`` and
``gap`` are reals in mm.  A bad cell file is a :class:`CellNamesError` (a
:class:`~somass.lang.errors.PlanError`) whose text is the loader's own
``PATH:LINE:COL: error: field F: message``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from somass.cellfile import CellFileError, NominalCell, document_from_mapping, load_cell, nominal_cell
from somass.geometry import Transform
from somass.lang.errors import Diagnostic, PlanError, Span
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


class CellNamesError(PlanError):
    """A cell file the checker cannot use: its diagnostic is at the offending key; its text is the loader's."""

    def __init__(self, error: CellFileError):
        self.cell_error = error
        super().__init__([Diagnostic(error.path, Span.at(max(error.line, 1), max(error.col, 1)), error.detail)])
        self.args = (str(error),)

    def __str__(self) -> str:
        return str(self.cell_error)


def names_of(cell: NominalCell) -> CellNames:
    """The symbol table of a nominal cell: its constants, then its locations (``bN.get`` included)."""
    syms: dict[str, Symbol] = {}
    for cname, kind in CONSTANTS.items():
        syms[cname] = Symbol(cname, kind, float(cell.constants[cname]))
    for lname, loc in cell.locations.items():
        syms[lname.lower()] = Symbol(lname.lower(), Kind.TRANSFORM, loc)
    return CellNames(cell.path, syms)


def names_from_toml(data: Mapping, path: str = "<cell>") -> CellNames:
    """The symbol table of an already parsed cell file (its errors name the field, with no line)."""
    try:
        return names_of(nominal_cell(document_from_mapping(data, path)))
    except CellFileError as e:
        raise CellNamesError(e) from None


def load_cell_names(path: str | Path) -> CellNames:
    """Read a cell file with the one loader; any mistake in it is a :class:`CellNamesError` at its line."""
    try:
        return names_of(load_cell(path))
    except CellFileError as e:
        raise CellNamesError(e) from None


def default_cell_path() -> Path:
    """The cell a command uses when it is given none: the bundled ``default`` (decided in :mod:`somass.data`)."""
    from somass.data import default_cell

    return default_cell()
