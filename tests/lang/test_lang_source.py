"""Input somass check cannot take gets a clear error, never a traceback."""
import pytest

from somass.lang.cellnames import load_cell_names, names_from_toml
from somass.lang.check import check_bytes, check_file
from somass.lang.errors import PlanError
from somass.lang.source import MAX_BYTES
from somass.registry import Kind

BAD_BYTES = [
    (b"", (1, 1), "empty file"),
    (b"  \n\n\t\n", (1, 1), "empty file"),
    (b"CALL sinit()\n\x00\x01\x02", (2, 1), "binary file"),
    (b"CALL sinit()\nx = \xff\xfe\n", (2, 5), "not UTF-8"),
    (b"x" * (MAX_BYTES + 1), (1, 1), "too large"),
    (b"x = " + b"(" * 1000 + b"1" + b")" * 1000, (1, 1), "nested too deeply"),
]


@pytest.mark.parametrize("data,where,fragment", BAD_BYTES, ids=["empty", "blank", "binary", "latin1", "huge", "deep"])
def test_bad_input_is_a_diagnostic(data, where, fragment):
    ds = check_bytes(data, "b.txt")
    assert len(ds) >= 1
    assert fragment in ds[0].message
    assert (ds[0].span.line, ds[0].span.col) == where


def test_files(tmp_path):
    (tmp_path / "big.txt").write_bytes(b";" * (MAX_BYTES + 10))
    assert "too large" in check_file(tmp_path / "big.txt")[0].message
    assert "no such file" in check_file(tmp_path / "nope.txt")[0].message
    assert "directory" in check_file(tmp_path)[0].message
    (tmp_path / "bom.txt").write_bytes("\ufeffCALL sinit()\r\n".encode())
    assert check_file(tmp_path / "bom.txt") == []


def test_cell_names_from_the_default_cell():
    names = load_cell_names("plans/cells/default.toml")
    for n in ["b1.get", "b7.get", "centre", "table"]:
        assert names.get(n).kind is Kind.TRANSFORM
    assert names.get("gap").kind is Kind.REAL and names.get("gap").value == 2.0
    assert names.get("drop").kind is Kind.SYMBOL
    assert names.get("cube").value == 30.0
    assert names.get("b4.get").value.position[:2] == (260.0, 480.0)


BAD_CELLS = [
    ({"gap": "two"}, "field gap: "),
    ({"locations": {"centre": [1, 2]}}, "field locations.centre: "),
    ({"locations": {"centre": [1, 2, "z"]}}, "field locations.centre: "),
    ({"parts": {"b1": {"piece": "ell"}}}, "field parts.b1.get: "),
    ({"parts": {"b1": 3}}, "field parts.b1: "),
    ({"locations": [1]}, "field locations: "),
]


@pytest.mark.parametrize("data,fragment", BAD_CELLS)
def test_bad_cell_fields_are_named(data, fragment):
    import tomllib

    cell = {**tomllib.loads(open("plans/cells/default.toml").read()), **data}   # one mistake in a whole cell
    with pytest.raises(PlanError) as ei:
        names_from_toml(cell, "cell.toml")
    assert fragment in ei.value.first.message


def test_bad_toml_names_line(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text("gap = 2\n[locations\n")
    with pytest.raises(PlanError) as ei:
        load_cell_names(p)
    assert ei.value.first.span.line == 2 and "bad TOML" in ei.value.first.message
