"""Where a key of a cell file is written: its line and column (``tomllib`` gives no positions).

A light scan of the TOML text: it follows table headers (``[parts.b4]``,
``[[x]]``), ``key = value`` lines (dotted and quoted keys too) and skips the
insides of multi-line strings and arrays, so that an error about the field
``parts.b4.get`` points at the line where ``get`` is written under
``[parts.b4]``.  A field that is not written (a missing key) is placed at the
closest table that is: ``parts.b4`` for ``parts.b4.get``, else line 1.
"""
from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field

_BARE = re.compile(r"[A-Za-z0-9_-]+")
_INDEX = re.compile(r"\[\d+\]$")


def _split_key(s: str) -> tuple[list[str], int] | None:
    """The parts of a (possibly dotted, possibly quoted) key at the start of *s*, and where it ends."""
    parts: list[str] = []
    i, n = 0, len(s)
    while True:
        while i < n and s[i] in " \t":
            i += 1
        if i >= n:
            return None
        if s[i] in "\"'":
            q = s[i]
            j = i + 1
            buf = []
            while j < n and s[j] != q:
                if q == '"' and s[j] == "\\" and j + 1 < n:
                    buf.append(s[j + 1])
                    j += 2
                    continue
                buf.append(s[j])
                j += 1
            if j >= n:
                return None
            parts.append("".join(buf))
            i = j + 1
        else:
            m = _BARE.match(s, i)
            if not m:
                return None
            parts.append(m.group(0))
            i = m.end()
        while i < n and s[i] in " \t":
            i += 1
        if i < n and s[i] == ".":
            i += 1
            continue
        return parts, i


def _scan_value(s: str, start: int, in_ml: str | None,
                on_bracket: Callable[[str, int], None]) -> str | None:
    """Walk a line's value part from *start*, calling *on_bracket(char, index)* for each bracket outside strings and comments.

    Returns the quote of a multi-line string still open at the end of the
    line (or None), so the caller can carry it to the next line.  One walker
    serves both the key index and the nesting guard, so the two can never
    disagree about what is inside a string.
    """
    i, n = start, len(s)
    while i < n:
        if in_ml:
            j = s.find(in_ml, i)
            if j < 0:
                return in_ml
            i, in_ml = j + 3, None
            continue
        c = s[i]
        if c == "#":
            break
        if s.startswith('"""', i) or s.startswith("'''", i):
            in_ml = s[i:i + 3]
            i += 3
            continue
        if c in "\"'":
            j = i + 1
            while j < n and s[j] != c:
                j += 2 if (c == '"' and s[j] == "\\") else 1
            i = j + 1
            continue
        if c in "[]{}":
            on_bracket(c, i)
        i += 1
    return in_ml


def _value_depth(s: str, depth: int, in_ml: str | None) -> tuple[int, str | None]:
    """Bracket depth after scanning *s* (a line's value part), and an open multi-line string's quote."""
    box = [depth]

    def on_bracket(c: str, _i: int) -> None:
        box[0] = box[0] + 1 if c in "[{" else max(0, box[0] - 1)

    in_ml = _scan_value(s, 0, in_ml, on_bracket)
    return box[0], in_ml


@dataclass(frozen=True)
class KeyIndex:
    """Dotted key → (line, column) of where it is written in one cell file's text."""

    places: dict[str, tuple[int, int]] = field(default_factory=dict)

    @staticmethod
    def of(text: str) -> "KeyIndex":
        places: dict[str, tuple[int, int]] = {}
        table: list[str] = []
        depth, in_ml = 0, None
        for ln, line in enumerate(text.splitlines(), start=1):
            if depth or in_ml:
                depth, in_ml = _value_depth(line, depth, in_ml)
                continue
            stripped = line.lstrip(" \t")
            col = len(line) - len(stripped) + 1
            if not stripped or stripped.startswith("#"):
                continue
            if stripped.startswith("["):
                inner = stripped[2:] if stripped.startswith("[[") else stripped[1:]
                got = _split_key(inner)
                if got is not None:
                    table = got[0]
                    for k in range(1, len(table) + 1):
                        places.setdefault(".".join(table[:k]), (ln, col))
                continue
            got = _split_key(stripped)
            if got is None:
                continue
            parts, end = got
            rest = stripped[end:]
            if not rest.startswith("="):
                continue
            full = table + parts
            for k in range(len(table) + 1, len(full) + 1):
                places.setdefault(".".join(full[:k]), (ln, col))
            depth, in_ml = _value_depth(rest[1:], 0, None)
        return KeyIndex(places)

    def find(self, dotted: str | None) -> tuple[int, int]:
        """Where *dotted* (``parts.b4.cubes[2]``) is written, or its nearest written parent; (1, 1) if none."""
        if not dotted:
            return (1, 1)
        key = dotted
        while _INDEX.search(key):
            key = _INDEX.sub("", key)
        parts = key.split(".")
        for k in range(len(parts), 0, -1):
            hit = self.places.get(".".join(parts[:k]))
            if hit is not None:
                return hit
        return (1, 1)


def deepest_nesting(text: str, limit: int | None = None) -> tuple[int, int, int]:
    """The deepest nesting of arrays and inline tables in *text*: (depth, line, column where it is reached).

    With *limit*, the place is where the nesting first goes deeper than *limit*.

    Table headers are not nesting.  Linear in the text, and not recursive, so
    it can be asked before ``tomllib`` (which recurses) sees the text.
    """
    best = (0, 1, 1)
    depth, ln = 0, 1
    in_ml: str | None = None

    def on_bracket(c: str, i: int) -> None:
        nonlocal depth, best
        if c in "[{":
            depth += 1
            if depth > best[0]:
                past = limit is not None and best[0] > limit
                best = (depth, best[1], best[2]) if past else (depth, ln, i + 1)
        else:
            depth = max(0, depth - 1)

    for ln, line in enumerate(text.splitlines(), start=1):
        start = 0
        if not depth and not in_ml:
            stripped = line.lstrip(" \t")
            if stripped.startswith("["):
                continue
            eq = stripped.find("=")
            if eq < 0:
                continue
            start = len(line) - len(stripped) + eq + 1
        in_ml = _scan_value(line, start, in_ml, on_bracket)
    return best
