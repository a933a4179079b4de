"""Known mistakes: lark parser states mapped to friendly messages (docs/architecture.md §10).

Each row is a message and example lines that make the parser fail in the
state the message describes.  :func:`somass.lang.parser.parse` asks lark's
``UnexpectedToken.match_examples`` which row the failing state belongs to.
A test runs every example and checks it maps to its own row.
"""
from __future__ import annotations

KNOWN_MISTAKES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("missing ')': the argument list is not closed",
     ("CALL zget(b4.get", "CALL zget(", "CALL zpcalc(centre, b4.put, 1", "CALL zget(b4.get:RZ(0)", "x = RZ(90")),
    ("missing ')': the parenthesis is not closed",
     ("x = (1 + 2", "x = ((1)")),
    ("a module call needs parentheses: write 'CALL name(...)'",
     ("CALL sinit", "CALL zget b4.get")),
    ("CALL needs a module name",
     ("CALL (b4.get)", "CALL", "CALL 3")),
    ("missing argument: two commas in a row or a comma straight after '('",
     ("CALL zget(a,,b)", "CALL zget(,a)", "x = RZ(,1)")),
    ("a trailing comma: an argument is missing after ','",
     ("CALL zget(a,)", "x = TRANS(1,2,)")),
    ("missing operand after an operator",
     ("x = 1 +", "x = 2 *", "x = a:", "x = 3 /", "CALL zget(b4.get:)", "x = -")),
    ("a value is missing: nothing after '='",
     ("x =", "SET x =")),
    ("a module is called with CALL: write 'CALL name(...)'",
     ("zget(b4.get)", "sinit()")),
    ("IF needs THEN at the end of its line",
     ("IF x > 1", "IF x", "IF x == 1 AND y < 2")),
    ("WHILE needs DO at the end of its line",
     ("WHILE x > 1", "WHILE x", "WHILE x < 3 OR y > 2")),
    ("FOR needs 'TO' and an upper bound: FOR i = a TO b [STEP c]",
     ("FOR i = 1", "FOR i = 1 STEP 2")),
    ("compare with '==' (a single '=' is assignment)",
     ("IF x = 1 THEN", "WHILE x = 1 DO")),
    ("unbalanced ')': there is no '(' to close",
     ("CALL zget(a))", "x = 1)", "x = (1))")),
    ("two values with no operator between them",
     ("x = 1 2", "CALL zget(a b)", "x = RZ(90) RZ(0)")),
    ("an assignment needs '=': write 'name = value'",
     ("x 3", "SET x 3", "b4.get RZ(0)")),
)
