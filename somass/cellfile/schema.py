"""One way to read a table of a cell file into a frozen dataclass, naming every mistake (docs/architecture.md §6).

Both sides use it: the nominal loader for ``[hand]`` and ``[edge]``, and the
simulator for what the software must never see (``[physics]``, ``[camera]``,
error models, placement ranges).  A table is read against a *base* instance
(the defaults) and a table of :class:`Bound`\\ s, so a section is declared,
not parsed field by field:

* the base value's type says what a key must hold: ``bool``, an integer, a
  number, a tuple of that many numbers (integers if the defaults are), or a
  nested dataclass (a sub-table, read the same way);
* a :class:`Bound` gives the range a number must lie in, marks a ``[low,
  high]`` pair, or the length of a vector whose default is None;
* an unknown key, a wrong type, a value out of range, NaN or a number beyond
  the float range is a :class:`~somass.cellfile.errors.CellFileError` at the
  key's line.

Without a bound, a number must be positive and an integer at least 1 (most of
a cell's constants are sizes, speeds and counts).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Iterable, Mapping

from somass.cellfile.errors import CellFileError
from somass.cellfile.locate import KeyIndex

#: How much of a bad value a message quotes (a 4,000-digit number or a deep array is cut).
SHOWN = 60


@dataclass(frozen=True)
class Bound:
    """What a key's number (or each number of its vector) may be."""

    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False     #: the low end excluded (``> lo`` rather than ``>= lo``)
    pair: bool = False        #: a ``[low, high]`` range: the first no larger than the second
    n: int | None = None      #: the length of a vector whose default is None
    integer: bool = False     #: whole numbers only

    def admits(self, v: float) -> bool:
        above = v > self.lo if self.lo_open else v >= self.lo
        return above and v <= self.hi

    def describe(self) -> str:
        lo = "(" if self.lo_open else "["
        return f"{lo}{self.lo:g}, {self.hi:g}]"


#: A number with no declared bound must be positive.
POSITIVE = Bound(0.0, math.inf, lo_open=True)
#: An integer with no declared bound must be at least 1.
COUNT = Bound(1, math.inf, integer=True)
#: A vector with no declared bound: any finite numbers.
ANY = Bound()


def show(v: Any) -> str:
    """A short repr of a value for a message (never fails, never long)."""
    try:
        text = repr(v)
    except (ValueError, RecursionError):
        text = f"<a {type(v).__name__}>"
    return text if len(text) <= SHOWN else text[:SHOWN - 1] + "…"


def real(v: Any) -> float | None:
    """*v* as a finite float, or None (a bool, a string, NaN, infinity, an integer beyond the float range)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    try:
        f = float(v)
    except OverflowError:
        return None
    return f if math.isfinite(f) else None


class Reader:
    """Reads values of one cell file, raising located errors: ``Reader(path, index).fail(field, msg)``."""

    def __init__(self, path: str, index: KeyIndex | None = None):
        self.path = str(path)
        self.index = index if index is not None else KeyIndex()

    def fail(self, field: str | None, message: str) -> CellFileError:
        line, col = self.index.find(field) if self.index.places else (0, 0)
        return CellFileError(self.path, message, field, line, col)

    # --- single values ---------------------------------------------------
    def number(self, v: Any, field: str, bound: Bound = POSITIVE) -> float:
        f = real(v)
        if f is None:
            what = "a finite number" if isinstance(v, (int, float)) and not isinstance(v, bool) else "a number"
            raise self.fail(field, f"expected {what}, got {show(v)}")
        if bound.integer and not f.is_integer():
            raise self.fail(field, f"expected a whole number, got {show(v)}")
        if not bound.admits(f):
            raise self.fail(field, f"{f:g} is outside {bound.describe()}")
        return f

    def numbers(self, v: Any, n: int, field: str, bound: Bound = ANY, what: str = "") -> tuple[float, ...]:
        vals = [real(x) for x in v] if isinstance(v, list) and len(v) == n else None
        if vals is None or any(x is None for x in vals):
            shape = what or f"{n} numbers"
            numeric = isinstance(v, list) and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
            if vals is not None and numeric:
                raise self.fail(field, f"expected {shape}, got {show(v)}: every number must be finite")
            raise self.fail(field, f"expected {shape}, got {show(v)}")
        out = tuple(float(x) for x in vals)   # type: ignore[arg-type]
        if bound.integer and not all(x.is_integer() for x in out):
            raise self.fail(field, f"expected whole numbers, got {show(v)}")
        if not all(bound.admits(x) for x in out):
            raise self.fail(field, f"{show(list(out))} has a value outside {bound.describe()}")
        if bound.pair and out[0] > out[1]:
            raise self.fail(field, f"a range is [low, high], got {show(list(out))}")
        return out

    def table(self, doc: Mapping[str, Any], key: str, where: str = "", required: bool = False) -> Mapping[str, Any]:
        """The sub-table *key* of *doc* (empty when absent and not *required*)."""
        field = f"{where}{key}"
        if key not in doc:
            if required:
                raise self.fail(field, "missing table")
            return {}
        v = doc[key]
        if not isinstance(v, Mapping):
            raise self.fail(field, f"expected a table, got {show(v)}")
        return v

    def string(self, v: Any, field: str) -> str:
        if not isinstance(v, str) or not v:
            raise self.fail(field, f"expected a name (a string), got {show(v)}")
        return v

    # --- a whole table ----------------------------------------------------
    def fill(self, base: Any, tab: Mapping[str, Any], where: str,
             bounds: Mapping[str, Any] | None = None, shared: Iterable[str] = ()) -> Any:
        """*base* (a frozen dataclass instance) with the keys of *tab* read into it.

        *bounds* maps a field name to its :class:`Bound` (or, for a nested
        dataclass, to the bounds of its own fields).  Keys in *shared* belong
        to the nominal cell, which has read and checked them already: they
        are accepted and left alone here.
        """
        bounds = bounds or {}
        shared = set(shared)
        known = {f.name for f in dataclasses.fields(base) if f.init}
        kw: dict[str, Any] = {}
        for k, v in tab.items():
            field = f"{where}.{k}"
            if k in shared:
                continue
            if k not in known:
                listing = ", ".join(sorted(known | shared))
                raise self.fail(field, f"unknown key (known: {listing})")
            kw[k] = self._value(getattr(base, k), v, field, bounds.get(k))
        return dataclasses.replace(base, **kw) if kw else base

    def _value(self, cur: Any, v: Any, field: str, bound: Any) -> Any:
        if dataclasses.is_dataclass(cur) and not isinstance(cur, type):
            if not isinstance(v, Mapping):
                raise self.fail(field, f"expected a table, got {show(v)}")
            return self.fill(cur, v, field, bound if isinstance(bound, Mapping) else None)
        if isinstance(cur, bool):
            if not isinstance(v, bool):
                raise self.fail(field, f"expected true or false, got {show(v)}")
            return v
        if isinstance(cur, str):
            return self.string(v, field)
        if isinstance(cur, int):
            return int(self.number(v, field, bound or COUNT))
        if isinstance(cur, float):
            return self.number(v, field, bound or POSITIVE)
        if isinstance(cur, tuple) or cur is None:
            b = bound or ANY
            n = len(cur) if isinstance(cur, tuple) else b.n
            if n is None:
                raise TypeError(f"{field}: a vector field with no default needs Bound(n=...)")
            ints = isinstance(cur, tuple) and all(isinstance(x, int) and not isinstance(x, bool) for x in cur)
            if ints and not b.integer:
                b = dataclasses.replace(b, integer=True)
            got = self.numbers(v, n, field, b)
            return tuple(int(x) for x in got) if ints else got
        raise TypeError(f"{field}: no reading for a {type(cur).__name__} default")
