"""somass check's rules, one table row per rule (docs/architecture.md §4)."""
import pytest

from somass.lang.cellnames import load_cell_names
from somass.lang.check import check_text
from somass.registry import default_registry

CELL = load_cell_names("plans/cells/default.toml")
REG = default_registry()


def diags(src):
    return check_text(src, "c.txt", REG, CELL)


CLEAN = [
    "CALL sinit()",
    "CALL zjustz(b4.get, 2)",
    "CALL zpcalc(centre, b4.put, 1,-1.2,2*gap, 0*gap, drop)\nCALL zput(b4.put:RZ(-270))",
    "CALL reach(b4.get)\nCALL zget(b4.get:RZ(0))",
    "CALL zmanip(table, RZ(-180):RY(-90),1,0,2,RZ(0),0,0,2)",
    "p = b4.get:RZ(90)\nCALL zget(p)",
    "SET p = SHIFT(centre, 0, 0, 2*cube)\nCALL zput(p)",
    "CALL ZGET(B4.GET)",
    "FOR i = 1 TO 3\nCALL zget(b4.get:RZ(90*i))\nEND",
    "n = 0\nWHILE n < 3 DO\nn = n + 1\nEND",
    "IF gap > 1 THEN\nCALL zget(NULL)\nELSE\nCALL zget(INVERSE(table))\nEND",
    ".PROGRAM demo(q)\nCALL zget(q)\n.END",
    "CALL zget(b4.get)   ; a comment\n\n.END\n; trailing comments are fine\n",
]


@pytest.mark.parametrize("src", CLEAN)
def test_clean(src):
    assert [d.format() for d in diags(src)] == []


PROBLEMS = [
    # rule, source, (line, col), fragment
    ("syntax", "CALL zget(b4.get", (1, 17), "missing ')'"),
    ("unknown module", "CALL zgett(b4.get)", (1, 6), "unknown module 'zgett'; did you mean 'zget'?"),
    ("unknown module, no hint", "CALL frobnicate(1)", (1, 6), "unknown module 'frobnicate'"),
    ("unknown function", "CALL zget(RQ(90))", (1, 11), "unknown function 'RQ'; did you mean 'RZ'?"),
    ("module used as function", "x = zget(1)", (1, 5), "is a module, not a function"),
    ("function arity", "CALL zget(TRANS(1, 2))", (1, 11), "TRANS takes 3 arguments, but 2 are given"),
    ("module arity", "CALL zget(b4.get, 1)", (1, 1), "'zget' takes 1 argument (loc), but 2 are given"),
    ("module arity, none", "CALL sinit(1)", (1, 1), "'sinit' takes 0 arguments"),
    ("real for location", "CALL zget(3)", (1, 11), "argument 1 of 'zget' (loc) must be a transformation, not a real"),
    ("location for real", "CALL zjustz(b4.get, centre)", (1, 21), "(n) must be a real, not a transformation"),
    ("real to function", "x = RZ(centre)", (1, 8), "argument 1 of RZ must be a real"),
    ("':' on a real (left)", "x = 1:RZ(3)", (1, 5), "':' composes transformations, but its left operand is a real"),
    ("':' on a real (right)", "x = centre:gap", (1, 12), "its right operand is a real"),
    ("arithmetic on transform", "x = centre + 1", (1, 5), "'+' needs numbers, but its left operand is a transformation"),
    ("unary minus on transform", "x = -centre", (1, 6), "unary '-' must be a real"),
    ("symbol expected", "CALL zpcalc(centre, b4.put, 1, 1, 0, 0, 3)", (1, 41), "(mode) must be a symbol such as drop"),
    ("written param needs variable", "CALL zpcalc(centre, b4.put:RZ(0), 1, 1, 0, 0, drop)", (1, 21), "is written by the module, so it needs a variable"),
    ("inout needs variable", "CALL reach(b4.get:RZ(0))", (1, 12), "(p) is written by the module"),
    ("undefined name", "CALL zput(b4.put)", (1, 11), "undefined name 'b4.put'"),
    ("undefined, did you mean", "CALL zget(b9.get)", (1, 11), "did you mean 'b7.get'?"),
    ("inout must be defined", "CALL reach(b8.get)", (1, 12), "undefined name 'b8.get'"),
    ("defined later is still undefined here", "CALL zput(b4.put)\nCALL zpcalc(centre, b4.put, 1,1,0,0,drop)", (1, 11), "undefined name"),
    ("reserved word: keyword", "end = 3", (1, 1), "'end' is a reserved word"),
    ("reserved word: function", "rz = 3", (1, 1), "'rz' is a reserved word (a function)"),
    ("reserved word: constant", "SET null = centre", (1, 5), "'null' is a reserved word (a constant)"),
    ("reserved word: FOR variable", "FOR trans = 1 TO 2\nEND", (1, 5), "'trans' is a reserved word"),
    ("reserved word: written arg", "CALL reach(RZ)", (1, 12), "'RZ' is a reserved word"),
    ("function without parentheses", "CALL zget(RZ)", (1, 11), "'RZ' is a function"),
    (".END last", ".END\nCALL sinit()", (2, 1), "'.END' must come last"),
    ("condition on a transform", "IF centre THEN\nEND", (1, 4), "a condition must be a real"),
    ("comparison of transforms", "IF centre == table THEN\nEND", (1, 4), "the left side of '==' must be a real"),
    ("FOR bound", "FOR i = 1 TO centre\nEND", (1, 14), "the FOR loop's bound must be a real"),
]


@pytest.mark.parametrize("rule,src,where,fragment", PROBLEMS, ids=[p[0] for p in PROBLEMS])
def test_each_rule(rule, src, where, fragment):
    ds = diags(src)
    assert ds, f"no diagnostic for rule {rule}"
    d = ds[0]
    assert fragment in d.message
    assert (d.span.line, d.span.col) == where
    assert d.format().startswith(f"c.txt:{where[0]}:{where[1]}: error: ")


def test_out_parameter_defines_the_variable_for_later_lines():
    src = "CALL zpcalc(centre, b4.put, 1,-1.2,2*gap, 0*gap, drop)\nCALL zput(b4.put:RZ(-270))"
    assert diags(src) == []


def test_several_errors_per_file():
    src = "CALL zgett(b4.get)\nCALL zget(3)\nCALL zput(b4.put)\nx = 1:RZ(0)\n"
    ds = diags(src)
    assert [d.span.line for d in ds] == [1, 2, 3, 4]


def test_an_undefined_name_is_reported_once():
    ds = diags("CALL zget(b9.get)\nCALL zput(b9.get)")
    assert len(ds) == 1


def test_assignment_gives_the_variable_a_kind():
    assert "must be a transformation, not a real" in diags("p = 3\nCALL zget(p)")[0].message


def test_a_wrong_arity_does_not_cascade():
    ds = diags("CALL zpcalc(centre, b4.put)\nCALL zput(b4.put:RZ(0))")
    assert len(ds) == 1 and "takes 7 arguments" in ds[0].message
