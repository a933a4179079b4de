"""Property: whatever a cell file says, loading it gives a cell or one located CellFileError, nothing else.

Each example takes the default cell and rewrites the values of a few of its
keys with awkward ones (huge, tiny, NaN, infinite, wrong types, deep or ragged
arrays, unknown keys, broken TOML).  Loading runs the whole loader: the
nominal cell and every section the simulator reads.
"""
from __future__ import annotations

import re
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sim.cellfile import parse
from somass.cellfile import CellFileError

DEFAULT = (Path(__file__).resolve().parents[1] / "plans" / "cells" / "default.toml").read_text(encoding="utf-8")
LINES = DEFAULT.splitlines()
#: The lines of the default cell that set a key (the ones a mutation rewrites).
KEYED = [i for i, line in enumerate(LINES) if re.match(r"^[A-Za-z_]+\s*=", line)]

_scalar = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-10**30, max_value=10**30).map(str),
    st.sampled_from(["nan", "inf", "-inf", "1e308", "1e-308", "0", "-0.0", "true", "\"x\"", "''", "{}", "[]",
                     "9" * 400, "1" + "0" * 4400, "[[[[[[[[[[1]]]]]]]]]]", "{ a = 1 }", "[1, \"a\"]", "[",
                     "\"\"\"", "1979-05-27", "0x1F", "1_000"]),
)
_value = st.recursive(_scalar, lambda inner: st.lists(inner, max_size=5).map(lambda xs: "[" + ", ".join(xs) + "]"),
                      max_leaves=12)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.sampled_from(KEYED), _value), min_size=1, max_size=4),
       st.booleans())
def test_any_rewrite_of_the_default_cell_loads_or_fails_located(edits, extra_key):
    lines = list(LINES)
    for i, value in edits:
        key = lines[i].split("=", 1)[0].rstrip()
        lines[i] = f"{key} = {value}"
    if extra_key:
        lines.insert(KEYED[len(edits) % len(KEYED)], "surprise = 1")
    text = "\n".join(lines) + "\n"
    try:
        parse(text, "f.toml")
    except CellFileError as e:
        assert str(e).startswith("f.toml:") and ": error: " in str(e)
        assert e.line >= 1 and e.col >= 1
