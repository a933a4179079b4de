"""Our own small expression evaluator (docs/architecture.md §4: never Python's ``eval``).

It walks the AST: reals are floats, transformations are
:class:`~somass.geometry.Transform` (mm, degrees), ``:`` is composition.
A type or domain error is an :class:`EvalError` carrying the span, which the
interpreter turns into a plan failure at that line.

Every value it returns is finite: an operation or function whose result
overflows to infinity or is not a number (``1e308*2``, ``RZ(1e308*2)``) is an
:class:`EvalError` at that operation, and so is reading a variable that
holds a non-finite value, so no ``inf`` or ``nan`` ever reaches a module or
a ``FOR`` loop (limits: docs/limits.md).
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from somass.lang import ast
from somass.lang.builtins import CONSTANTS, function
from somass.lang.errors import Span
from somass.geometry import Transform
from somass.lang.limits import finite_transform


class EvalError(Exception):
    def __init__(self, span: Span, message: str):
        super().__init__(message)
        self.span, self.message = span, message


def _num(v, span: Span, what: str) -> float:
    if isinstance(v, Transform) or not isinstance(v, (int, float)):
        raise EvalError(span, f"{what} must be a number, not a transformation")
    return float(v)


def _tf(v, span: Span, what: str) -> Transform:
    if not isinstance(v, Transform):
        raise EvalError(span, f"{what} must be a transformation, not a real")
    return v


def _finite(v, span: Span, what: str):
    """*v* when it is finite; an :class:`EvalError` naming *what* produced it otherwise."""
    if isinstance(v, Transform):
        if not finite_transform(v):
            raise EvalError(span, f"{what} is not a finite transformation (a number in it overflowed)")
    elif isinstance(v, (int, float)) and not isinstance(v, bool) and not math.isfinite(v):
        raise EvalError(span, f"{what} is not a finite number ({v}: the arithmetic overflowed)")
    return v


def evaluate(e, lookup: Callable[[str, Span], object]):
    """The value of expression *e*, always finite; *lookup(name, span)* gives a variable's value (or raises EvalError)."""
    if isinstance(e, ast.Num):
        return _finite(e.value, e.span, "the number")
    if isinstance(e, ast.Var):
        return _finite(_evaluate(e, lookup), e.span, f"'{e.name}'")
    if isinstance(e, ast.Func):
        return _finite(_evaluate(e, lookup), e.span, f"the value of {e.name.upper()}(…)")
    if isinstance(e, ast.BinOp):
        return _finite(_evaluate(e, lookup), e.span, f"the result of '{e.op}'")
    return _finite(_evaluate(e, lookup), e.span, "the result")


def _evaluate(e, lookup: Callable[[str, Span], object]):
    if isinstance(e, ast.Num):
        return e.value
    if isinstance(e, ast.Var):
        up = e.name.upper()
        if up in CONSTANTS:
            return CONSTANTS[up][1]
        return lookup(e.name, e.span)
    if isinstance(e, ast.Func):
        b = function(e.name)
        if b is None:
            raise EvalError(e.name_span, f"unknown function '{e.name}'")
        if len(e.args) != len(b.params):
            raise EvalError(e.span, f"{b.name} takes {len(b.params)} arguments, not {len(e.args)}")
        vals = []
        for i, (k, a) in enumerate(zip(b.params, e.args), start=1):
            v = evaluate(a, lookup)
            what = f"argument {i} of {b.name}"
            vals.append(_tf(v, a.span, what) if k.value == "transform" else _num(v, a.span, what))
        try:
            with np.errstate(over="ignore", invalid="ignore"):  # an overflow is reported by _finite, by name
                return b.impl(*vals)
        except (ValueError, ArithmeticError) as exc:  # e.g. INVERSE of a singular matrix
            raise EvalError(e.span, f"{b.name}(…) cannot be computed: {exc}") from None
    if isinstance(e, ast.Unary):
        v = _num(evaluate(e.operand, lookup), e.operand.span, f"the operand of '{e.op}'")
        return -v if e.op == "-" else v
    if isinstance(e, ast.BinOp):
        left, right = evaluate(e.left, lookup), evaluate(e.right, lookup)
        if e.op == ":":
            a, b = _tf(left, e.left.span, "the left of ':'"), _tf(right, e.right.span, "the right of ':'")
            with np.errstate(over="ignore", invalid="ignore"):  # an overflow is reported by _finite, by name
                return a @ b
        a = _num(left, e.left.span, f"the left of '{e.op}'")
        b = _num(right, e.right.span, f"the right of '{e.op}'")
        if e.op == "+":
            return a + b
        if e.op == "-":
            return a - b
        if e.op == "*":
            return a * b
        if e.op == "/":
            if b == 0:
                raise EvalError(e.right.span, "division by zero")
            return a / b
    if isinstance(e, ast.Compare):
        a = _num(evaluate(e.left, lookup), e.left.span, f"the left of '{e.op}'")
        b = _num(evaluate(e.right, lookup), e.right.span, f"the right of '{e.op}'")
        return float({"==": a == b, "<>": a != b, "<": a < b, ">": a > b, "<=": a <= b, ">=": a >= b}[e.op])
    if isinstance(e, ast.BoolOp):
        a = truth(evaluate(e.left, lookup), e.left.span)
        if e.op == "AND":
            return float(a and truth(evaluate(e.right, lookup), e.right.span))
        return float(a or truth(evaluate(e.right, lookup), e.right.span))
    if isinstance(e, ast.Not):
        return float(not truth(evaluate(e.operand, lookup), e.operand.span))
    raise AssertionError(f"unknown expression node {type(e).__name__}")


def truth(v, span: Span) -> bool:
    """VAL-II truth: a real is true when non-zero."""
    return _num(v, span, "a condition") != 0.0
