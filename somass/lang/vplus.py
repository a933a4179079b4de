"""The two readings of a plan's yaws, as a pass over the AST (thesis §4.1.3; docs/module-arguments.md).

* **right-handed**: the shared :class:`~somass.geometry.Transform`:
  ``RZ(a)`` turns the hand anticlockwise seen from above.  The somass planner
  writes its plans this way, and marks them with a ``; somass-target:``
  header.
* **V+**: a VAL-II/V+ hand location's z axis points down, so ``RZ(a)`` turns
  the hand clockwise seen from above.  The thesis's own plans (plan56,
  figure 4-5) were written for that controller, and build the chair only when
  read so (``tests/test_planner_plan56.py``).  Reading a plan the V+ way
  negates the angle of every ``RZ`` in it before it runs.

``auto`` reads a plan with a ``; somass-target:`` header right-handed and any
other plan the V+ way.
"""
from __future__ import annotations

import dataclasses
from typing import Any

from somass.lang import ast

#: The yaw readings ``somass run --yaw`` accepts.
READINGS = ("auto", "right", "vplus")


def yaw_reading(choice: str, has_header: bool) -> str:
    """Which reading a plan gets: *choice* unless it is ``auto``."""
    if choice not in READINGS:
        raise ValueError(f"unknown yaw reading {choice!r} (one of {', '.join(READINGS)})")
    if choice != "auto":
        return choice
    return "right" if has_header else "vplus"


def _negate_rz(node: Any) -> Any:
    if isinstance(node, tuple):
        return tuple(_negate_rz(n) for n in node)
    if not dataclasses.is_dataclass(node) or isinstance(node, type):
        return node
    if isinstance(node, ast.Func) and node.name.upper() == "RZ" and len(node.args) == 1:
        arg = _negate_rz(node.args[0])
        return dataclasses.replace(node, args=(ast.Unary("-", arg, arg.span),))
    changes = {}
    for f in dataclasses.fields(node):
        v = getattr(node, f.name)
        nv = _negate_rz(v)
        if nv is not v:
            changes[f.name] = nv
    return dataclasses.replace(node, **changes) if changes else node


def read_vplus(program: ast.Program) -> ast.Program:
    """The plan read the V+ way: every ``RZ(a)`` becomes ``RZ(-(a))`` (spans unchanged)."""
    return _negate_rz(program)


def read_yaws(program: ast.Program, reading: str) -> ast.Program:
    """*program* as it runs under *reading* (``right`` or ``vplus``, as :func:`yaw_reading` chose)."""
    if reading == "vplus":
        return read_vplus(program)
    if reading == "right":
        return program
    raise ValueError(f"unknown yaw reading {reading!r} (right or vplus)")
