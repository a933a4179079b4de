"""The fast lexer gives exactly lark's basic-lexer tokens, and the shape cache gives each line its own values."""
from pathlib import Path

import pytest
from lark import Lark

from somass.lang.lexer import PlanLexer
from somass.lang.parser import _lark, grammar_text, parse

ROOT = Path(__file__).resolve().parents[2]

SOURCES = [
    (ROOT / "plans" / "plan56.txt").read_text(),
    "call.me = end.x + if2 ; CALL comment\nIF a<=b AND c<>d THEN\nx = .5e1-2\n.PROGRAM p(a)\n.END\n",
    "SET p = SHIFT(b4.get, 1., 2e-3, -3):RZ(-90)\nWHILE NOT x==1 DO\nFOR i = 1 TO 3 STEP -1\n\tx=y\r\n",
]


@pytest.mark.parametrize("src", SOURCES)
def test_same_tokens_as_larks_basic_lexer(src):
    ref = Lark(grammar_text(), parser="lalr", lexer="basic", start=["start", "line"])
    want = [(t.type, str(t), t.line, t.column, t.end_column) for t in ref.lex(src)]
    got = [(t.type, str(t), t.line, t.column, t.end_column) for t in PlanLexer(_lark().lexer_conf).lex(src)]
    assert got == want


def test_lines_of_one_shape_keep_their_own_values_and_spans():
    prog = parse("x = 1 + 2\n  yy = 30 + 4\nCALL zget(b4.get:RZ(0))\nCALL zput(b5.put:RZ(-9))\n")
    a, b, c, d = prog.body
    assert (a.target.name, a.value.left.value, a.value.right.value) == ("x", 1.0, 2.0)
    assert (b.target.name, b.value.left.value, b.value.right.value) == ("yy", 30.0, 4.0)
    assert b.span.line == 2 and b.target.span.col == 3 and b.value.right.span.col == 13
    assert (c.name, c.args[0].left.name) == ("zget", "b4.get")
    assert (d.name, d.args[0].left.name, d.span.line) == ("zput", "b5.put", 4)
