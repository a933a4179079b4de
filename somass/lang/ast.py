"""The plan's abstract syntax tree: frozen dataclasses, each carrying its source span.

The tree is built after parsing (docs/architecture.md §4: a transformer handed to lark gets
no positions), by :mod:`somass.lang.parser`.  Statements are those of
figure 4-5 (``CALL``) plus VAL-II's assignment, ``SET`` and structured
``IF/WHILE/FOR`` for hand-written plans (§4.1.3).
"""
from __future__ import annotations

from dataclasses import dataclass

from somass.lang.errors import Span


# --- expressions -------------------------------------------------------------
@dataclass(frozen=True)
class Num:
    value: float
    span: Span


@dataclass(frozen=True)
class Var:
    """A variable or cell name; dotted names are one variable (``b4.get``)."""

    name: str
    span: Span


@dataclass(frozen=True)
class Func:
    """A built-in function call: ``RZ(90)``, ``TRANS(x, y, z)``, ``SHIFT(loc, dx, dy, dz)``."""

    name: str
    args: tuple["Expr", ...]
    span: Span
    name_span: Span


@dataclass(frozen=True)
class BinOp:
    """``+ - * /`` on reals, or ``:`` (composition) on transformations."""

    op: str
    left: "Expr"
    right: "Expr"
    span: Span


@dataclass(frozen=True)
class Unary:
    op: str  #: "-" or "+"
    operand: "Expr"
    span: Span


@dataclass(frozen=True)
class Compare:
    op: str
    left: "Expr"
    right: "Expr"
    span: Span


@dataclass(frozen=True)
class BoolOp:
    op: str  #: "AND" or "OR"
    left: "Cond"
    right: "Cond"
    span: Span


@dataclass(frozen=True)
class Not:
    operand: "Cond"
    span: Span


Expr = Num | Var | Func | BinOp | Unary
Cond = Expr | Compare | BoolOp | Not


# --- statements --------------------------------------------------------------
@dataclass(frozen=True)
class Call:
    """``CALL name(args)``: dispatch to a registered behavioural module."""

    name: str
    args: tuple[Expr, ...]
    span: Span
    name_span: Span


@dataclass(frozen=True)
class Assign:
    """``name = expr`` or ``SET name = expr``."""

    target: Var
    value: Expr
    span: Span
    set: bool = False


@dataclass(frozen=True)
class If:
    cond: Cond
    then: tuple["Stmt", ...]
    orelse: tuple["Stmt", ...]
    span: Span


@dataclass(frozen=True)
class While:
    cond: Cond
    body: tuple["Stmt", ...]
    span: Span


@dataclass(frozen=True)
class For:
    var: Var
    start: Expr
    stop: Expr
    step: Expr | None
    body: tuple["Stmt", ...]
    span: Span


Stmt = Call | Assign | If | While | For


@dataclass(frozen=True)
class Program:
    """A whole plan: an optional ``.PROGRAM name(params)`` header, statements, an optional ``.END``."""

    name: str | None
    params: tuple[Var, ...]
    body: tuple[Stmt, ...]
    span: Span
    path: str = "<plan>"
    end: Span | None = None


def walk_statements(body: tuple[Stmt, ...]):
    """Every statement, depth first, in source order (an explicit stack, no recursion limit)."""
    stack = list(reversed(body))
    while stack:
        s = stack.pop()
        yield s
        if isinstance(s, If):
            stack.extend(reversed(s.then + s.orelse))
        elif isinstance(s, (While, For)):
            stack.extend(reversed(s.body))
