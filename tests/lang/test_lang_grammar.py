"""Grammar tests, as tables: source → AST, or source → the error's line, column and message."""
import pytest

from somass.lang import ast
from somass.lang.errors import PlanError
from somass.lang.parser import parse


def only(src):
    prog = parse(src, "t.txt")
    assert len(prog.body) == 1
    return prog.body[0]


def shape(e):
    """A compact, span-free picture of an expression."""
    if isinstance(e, ast.Num):
        return e.value
    if isinstance(e, ast.Var):
        return e.name
    if isinstance(e, ast.Func):
        return (e.name, *map(shape, e.args))
    if isinstance(e, ast.BinOp):
        return (e.op, shape(e.left), shape(e.right))
    if isinstance(e, ast.Unary):
        return (e.op + "u", shape(e.operand))
    if isinstance(e, ast.Compare):
        return (e.op, shape(e.left), shape(e.right))
    if isinstance(e, ast.BoolOp):
        return (e.op, shape(e.left), shape(e.right))
    if isinstance(e, ast.Not):
        return ("NOT", shape(e.operand))
    raise AssertionError(e)


EXPRESSIONS = [
    ("2-1", ("-", 2.0, 1.0)),
    ("2 - -1", ("-", 2.0, ("-u", 1.0))),
    ("-2*3", ("*", ("-u", 2.0), 3.0)),
    ("1+2*3", ("+", 1.0, ("*", 2.0, 3.0))),
    ("(1+2)*3", ("*", ("+", 1.0, 2.0), 3.0)),
    ("8/4/2", ("/", ("/", 8.0, 4.0), 2.0)),
    ("2*gap", ("*", 2.0, "gap")),
    (".5e1", 5.0),
    ("1.", 1.0),
    ("b4.get", "b4.get"),
    ("b4.get:RZ(0)", (":", "b4.get", ("RZ", 0.0))),
    ("b7.put:RZ(-90):RZ(0)", (":", (":", "b7.put", ("RZ", ("-u", 90.0))), ("RZ", 0.0))),
    ("RZ(-180):RY(-90)", (":", ("RZ", ("-u", 180.0)), ("RY", ("-u", 90.0)))),
    ("TRANS(1, 2, 3)", ("TRANS", 1.0, 2.0, 3.0)),
    ("SHIFT(centre, 0, 0, 2*cube)", ("SHIFT", "centre", 0.0, 0.0, ("*", 2.0, "cube"))),
    ("NULL", "NULL"),
    ("call.me", "call.me"),
    ("end.x + if2", ("+", "end.x", "if2")),
    ("rz(90)", ("rz", 90.0)),
]


@pytest.mark.parametrize("src,expected", EXPRESSIONS)
def test_expressions(src, expected):
    s = only(f"x = {src}")
    assert isinstance(s, ast.Assign) and s.target.name == "x"
    assert shape(s.value) == expected


STATEMENTS = [
    ("CALL sinit()", ast.Call, lambda s: s.name == "sinit" and s.args == ()),
    ("call zget(b4.get:RZ(0))", ast.Call, lambda s: s.name == "zget" and len(s.args) == 1),
    ("Call Zpcalc(centre, b4.put, 1,-1.2,2*gap, 0*gap, drop)", ast.Call, lambda s: len(s.args) == 7),
    ("SET p = b4.get:RZ(90)", ast.Assign, lambda s: s.set and s.target.name == "p"),
    ("x = 3 ; a comment", ast.Assign, lambda s: shape(s.value) == 3.0),
    ("IF x > 1 AND NOT y == 2 THEN\nz = 1\nELSE\nz = 2\nEND", ast.If,
     lambda s: shape(s.cond) == ("AND", (">", "x", 1.0), ("NOT", ("==", "y", 2.0))) and len(s.then) == 1 and len(s.orelse) == 1),
    ("while i < 3 do\ni = i + 1\nend", ast.While, lambda s: len(s.body) == 1),
    ("FOR i = 1 TO 10 STEP 2\nCALL sinit()\nEND", ast.For,
     lambda s: s.var.name == "i" and shape(s.step) == 2.0 and len(s.body) == 1),
    ("FOR i = 1 TO 3\nEND", ast.For, lambda s: s.step is None and s.body == ()),
]


@pytest.mark.parametrize("src,cls,ok", STATEMENTS)
def test_statements(src, cls, ok):
    s = only(src)
    assert isinstance(s, cls)
    assert ok(s)


def test_header_end_comments_blank_lines_crlf_and_no_final_newline():
    src = "; plan\r\n.PROGRAM demo(a, b)\r\n\r\n  CALL sinit()   ; go\r\n.END"
    prog = parse(src, "t.txt")
    assert prog.name == "demo" and [p.name for p in prog.params] == ["a", "b"]
    assert len(prog.body) == 1 and prog.end is not None and prog.end.line == 5
    assert prog.body[0].span.line == 4 and prog.body[0].span.col == 3


def test_spans_are_one_based_and_cover_the_node():
    s = only("CALL zget(b4.get:RZ(0))")
    assert (s.name_span.line, s.name_span.col, s.name_span.end_col) == (1, 6, 10)
    arg = s.args[0]
    assert (arg.span.col, arg.span.end_col) == (11, 23)


def test_nodes_are_frozen():
    s = only("x = 1")
    with pytest.raises(Exception):
        s.value = None  # type: ignore[misc]


ERRORS = [
    # source, line, col, message fragment
    ("CALL zget(b4.get", 1, 17, "missing ')'"),
    ("CALL sinit()\nCALL zget(b4.get", 2, 17, "missing ')'"),
    ("x = 1 +", 1, 8, "missing operand"),
    ("end = 3", 1, 1, "reserved word"),
    ("CALL zget(a))", 1, 13, "unbalanced ')'"),
    ("x = 1 @ 2", 1, 7, "unexpected character '@'"),
    ("x = 'a'", 1, 5, "strings are not part"),
    ("ELSE", 1, 1, "ELSE without a matching IF"),
    ("END", 1, 1, "END without a matching"),
    ("IF x == 1 THEN\nCALL sinit()", 1, 1, "IF is never closed"),
    ("WHILE 1 DO\n", 1, 1, "WHILE is never closed"),
    ("IF 1 THEN\nELSE\nELSE\nEND", 3, 1, "a second ELSE"),
    (".END\nCALL sinit()", 2, 1, "'.END' must come last"),
    (".END\n.END", 2, 1, "a second '.END'"),
    ("CALL sinit()\n.PROGRAM p()", 2, 1, "'.PROGRAM' must be the first"),
    ("x = 1e999", 1, 5, "too large"),
    ("x = " + "(" * 1000 + "1" + ")" * 1000, 1, 1, "nested too deeply"),
    ("x = " + "-" * 1000 + "1", 1, None, "nested too deeply"),
]


@pytest.mark.parametrize("src,line,col,fragment", ERRORS)
def test_errors_name_line_and_column(src, line, col, fragment):
    with pytest.raises(PlanError) as ei:
        parse(src, "t.txt")
    d = ei.value.first
    assert fragment in d.message
    assert d.span.line == line
    if col is not None:
        assert d.span.col == col
    assert d.format().startswith(f"t.txt:{line}:")


def test_several_syntax_errors_in_one_file():
    src = "CALL zget(b4.get\nCALL sinit()\nx = 1 +\nCALL zput(\n"
    with pytest.raises(PlanError) as ei:
        parse(src, "t.txt")
    assert [d.span.line for d in ei.value.diagnostics] == [1, 3, 4]


def test_caret_points_at_the_column():
    with pytest.raises(PlanError) as ei:
        parse("CALL zget(b4.get", "p.txt")
    text = ei.value.first.format().splitlines()
    assert text[0] == "p.txt:1:17: error: missing ')': the argument list is not closed"
    assert text[1].strip() == "CALL zget(b4.get"
    assert text[2].index("^") == text[1].index("CALL") + 16
