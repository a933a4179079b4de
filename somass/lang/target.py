"""The plan's target header, ``; somass-target: {...}``, read and validated before anything runs.

The planner writes what the assembly should be into the plan it emits, as a
JSON object on a comment line (docs/planner.md, "The somass-target header";
thesis §4.1.2: the planner is told the final shape).  ``somass run`` scores
the finished assembly against it, so a header that cannot be scored against
must be refused *before* the cell moves, with ``FILE:LINE:COL: error:``.

:func:`read_target_header` checks, in this order:

* size: at most :data:`~somass.lang.limits.MAX_HEADER_BYTES` of JSON;
* a scan of the raw text (no recursion): nesting at most
  :data:`~somass.lang.limits.MAX_HEADER_DEPTH`, integers of at most
  :data:`~somass.lang.limits.MAX_HEADER_INT_DIGITS` digits, every number
  finite, no ``NaN`` / ``Infinity`` — each located at its column;
* JSON syntax, then that it is an object;
* the fields the scorer reads (``sim/score.py``): ``cells``/``parts`` and a
  ``figure`` list are lists of integer ``[i, j, k]`` cells within
  :data:`~somass.lang.limits.MAX_HEADER_CELL`; ``cube`` positive and finite;
  ``gap`` finite and >= 0; ``offset`` three whole numbers; ``origin`` a name
  or four finite numbers; ``pads`` pairs of finite numbers; ``extent`` three
  positive integers; names and ``order`` strings.  (Whether it has any
  cells at all is the scorer's question: ``--shape`` may supply them.)
"""
from __future__ import annotations

import json
import math
import re

from somass.lang.limits import (MAX_HEADER_BYTES, MAX_HEADER_CELL, MAX_HEADER_CELLS, MAX_HEADER_DEPTH,
                                MAX_HEADER_INT_DIGITS)

HEADER = re.compile(r"^\s*;\s*somass-target:\s*(.*)$", re.IGNORECASE)

#: A JSON number, as the scan meets it (json.loads is stricter; this only has to find the tokens).
_NUMBER = re.compile(r"-?\d+(\.\d+)?([eE][+-]?\d+)?")
#: The non-finite constants Python's json accepts and JSON does not.
_CONSTANTS = ("NaN", "Infinity", "-Infinity")


class HeaderError(ValueError):
    """A ``; somass-target:`` header that cannot be scored against; ``str()`` is ``FILE:LINE:COL: error: ...``."""

    def __init__(self, path: str, line: int, col: int, message: str):
        self.path, self.line, self.col, self.message = path, line, col, message
        super().__init__(f"{path}:{line}:{col}: error: the somass-target header {message}")


def _scan(body: str, fail) -> None:
    """Depth, integer length and finiteness of every number in the raw JSON *body*, located; no recursion."""
    depth = 0
    i, n = 0, len(body)
    while i < n:
        ch = body[i]
        if ch == '"':
            i += 1
            while i < n and body[i] != '"':
                i += 2 if body[i] == "\\" else 1
            i += 1
            continue
        if ch in "[{":
            depth += 1
            if depth > MAX_HEADER_DEPTH:
                fail(i, f"is nested too deeply (more than {MAX_HEADER_DEPTH} levels of [ and {{)")
        elif ch in "]}":
            depth -= 1
        elif ch == "-" or ch.isdigit():
            for c in _CONSTANTS:
                if body.startswith(c, i):
                    fail(i, f"has {c}, which is not a number (every number must be finite)")
            m = _NUMBER.match(body, i)
            if m is None:
                i += 1
                continue
            tok = m.group()
            if m.group(1) is None and m.group(2) is None:
                digits = len(tok.lstrip("-"))
                if digits > MAX_HEADER_INT_DIGITS:
                    fail(i, f"has an integer of {digits} digits (at most {MAX_HEADER_INT_DIGITS})")
            elif not math.isfinite(float(tok)):
                fail(i, f"has the number {tok[:20]}{'…' if len(tok) > 20 else ''}, beyond the range of a double")
            i = m.end()
            continue
        elif ch in "NI":
            for c in _CONSTANTS:
                if body.startswith(c, i):
                    fail(i, f"has {c}, which is not a number (every number must be finite)")
        i += 1


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _cells(v, where: str, field) -> None:
    if not isinstance(v, list) or not all(
            isinstance(c, list) and len(c) == 3 and all(_int(x) for x in c) for c in v):
        field(f"field {where}: expected a list of [i, j, k] integer cells")
    if len(v) > MAX_HEADER_CELLS:
        field(f"field {where}: {len(v)} cells (at most {MAX_HEADER_CELLS})")
    for c in v:
        if any(abs(x) > MAX_HEADER_CELL for x in c):
            field(f"field {where}: the cell {c} is too far out (indices at most {MAX_HEADER_CELL} in size)")


def validate(data, field) -> None:
    """Check the fields the scorer reads; *field(message)* raises."""
    if not isinstance(data, dict):
        field("must be a JSON object")
    key = "cells" if "cells" in data else "parts" if "parts" in data else None
    if key is not None:
        if not isinstance(data[key], dict):
            field(f"field {key}: expected an object of part name -> cells")
        for name, cs in data[key].items():
            _cells(cs, f"{key}.{name}", field)
    figure = data.get("figure")
    if figure is not None and not isinstance(figure, str):
        _cells(figure, "figure", field)
    if "cube" in data and not (_number(data["cube"]) and data["cube"] > 0):
        field("field cube: expected a positive finite number (mm)")
    if "gap" in data and not (_number(data["gap"]) and data["gap"] >= 0):
        field("field gap: expected a finite number >= 0 (mm)")
    if "offset" in data:
        off = data["offset"]
        if not (isinstance(off, list) and len(off) == 3 and all(_number(v) and float(v).is_integer()
                                                                and abs(v) <= MAX_HEADER_CELL for v in off)):
            field(f"field offset: expected 3 whole numbers (at most {MAX_HEADER_CELL} in size)")
    if "origin" in data:
        o = data["origin"]
        if not (isinstance(o, str) or (isinstance(o, list) and len(o) == 4 and all(_number(v) for v in o))):
            field("field origin: expected a location name or [x, y, z, yaw] of finite numbers")
    if "pads" in data:
        pv = data["pads"]
        if not isinstance(pv, dict) or not all(
                isinstance(v, list) and len(v) == 2 and all(_number(x) and abs(x) <= MAX_HEADER_CELL for x in v)
                for v in pv.values()):
            field("field pads: expected an object of part name -> [px, py] finite gaps")
    if "extent" in data:
        ex = data["extent"]
        if not (isinstance(ex, list) and len(ex) == 3 and all(_int(v) and 0 < v <= MAX_HEADER_CELL for v in ex)):
            field("field extent: expected 3 positive integers")
    for k in ("name", "cell"):
        if k in data and not isinstance(data[k], str):
            field(f"field {k}: expected a string")
    if "order" in data and not (isinstance(data["order"], list) and all(isinstance(v, str) for v in data["order"])):
        field("field order: expected a list of part names")
    if "pieces" in data and not (isinstance(data["pieces"], dict)
                                 and all(isinstance(v, str) for v in data["pieces"].values())):
        field("field pieces: expected an object of part name -> piece name")


def read_target_header(text: str, path: str = "<plan>") -> tuple[dict | None, int | None]:
    """The plan's target header (``; somass-target: {...}``) and its line, or (None, None).

    Raises :class:`HeaderError` naming the line and column of the first problem.
    """
    for n, line in enumerate(text.splitlines(), start=1):
        m = HEADER.match(line)
        if not m:
            continue
        body, start = m.group(1), m.start(1)

        def fail(pos: int, message: str):
            raise HeaderError(path, n, start + pos + 1, message)

        def field(message: str):
            raise HeaderError(path, n, start + 1, message)

        size = len(body.encode("utf-8"))
        if size > MAX_HEADER_BYTES:
            fail(0, f"is too large ({size} bytes; at most {MAX_HEADER_BYTES})")
        _scan(body, fail)
        try:
            data = json.loads(body)
        except json.JSONDecodeError as exc:
            fail(exc.colno - 1, f"is not valid JSON ({exc.msg})")
        except (ValueError, RecursionError) as exc:  # pragma: no cover - the scan refuses these first
            fail(0, f"is not valid JSON ({exc})")
        validate(data, field)
        return data, n
    return None, None
