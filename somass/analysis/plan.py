"""A plan as the analysis sees it: its calls, in order, each argument bound to the location it names (§7.2).

Chapter 7 reads a program as a sequence of calls whose arguments are "the
predefined locations: ``b1.get``, ``table``, ``b1.put``" (§7.2).  A call's
argument names a location when it is a variable, or a variable composed with
a grasp rotation (``b4.get:RZ(0)`` is about the part at ``b4.get``); a plain
assignment ``p = b4.get:RZ(90)`` makes ``p`` another name for it.  Any other
expression (``SHIFT(centre, …)``, ``NULL``) names no plan location: a new
variable assigned from it is a location of its own, and an argument that is
such an expression is about no location the analysis can follow.  A
``.PROGRAM``'s parameters are its caller's: unknown here.
"""
from __future__ import annotations

from dataclasses import dataclass

from somass.lang import ast
from somass.lang.builtins import CONSTANTS
from somass.lang.errors import Span
from somass.registry import ModuleSpec, Registry

#: What a binding is when the argument names no location the analysis can follow.
UNKNOWN = None


@dataclass(frozen=True)
class Arg:
    """One argument of a call: the parameter it fills, the plan location it names (or None), its mode."""

    param: str
    subject: str | None
    mode: str


@dataclass(frozen=True)
class PlanCall:
    """One ``CALL`` of a registered, plan-callable module, with its arguments bound."""

    index: int
    line: int
    col: int
    span: Span
    spec: ModuleSpec
    args: tuple[Arg, ...]

    @property
    def module(self) -> str:
        return self.spec.name

    def binding(self) -> dict[str, str | None]:
        return {a.param: a.subject for a in self.args}


def root(e: ast.Expr) -> str | None:
    """The variable an expression is about: ``b4.get`` for ``b4.get`` and ``b4.get:RZ(0):RZ(90)``.

    A built-in constant (``NULL``) is about no location.
    """
    if isinstance(e, ast.Var):
        return None if e.name.upper() in CONSTANTS else e.name.lower()
    if isinstance(e, ast.BinOp) and e.op == ":":
        return root(e.left)
    return None


class Binder:
    """Follows a plan's assignments so that an argument is bound to the location it names."""

    def __init__(self, unknown: tuple[str, ...] = ()):
        self.alias: dict[str, str | None] = {u.lower(): UNKNOWN for u in unknown}

    def copy(self) -> "Binder":
        b = Binder()
        b.alias = dict(self.alias)
        return b

    def subject(self, e: ast.Expr) -> str | None:
        r = root(e)
        if r is None:
            return UNKNOWN
        return self.alias.get(r, r)

    def assign(self, s: ast.Assign) -> str:
        """Record ``target = value``; returns the target (a location of its own when value names none)."""
        target = s.target.name.lower()
        r = root(s.value)
        self.alias[target] = self.alias.get(r, r) if r is not None else target
        return target

    def bind(self, c: ast.Call, spec: ModuleSpec) -> tuple[Arg, ...]:
        return tuple(Arg(p.name, self.subject(a), p.mode.value) for p, a in zip(spec.params, c.args))


def resolve(registry: Registry, c: ast.Call) -> ModuleSpec | None:
    """The spec of a call the analysis can read: registered, plan-callable and with the right arity."""
    r = registry.lookup(c.name)
    if r is None or not r.spec.plan_callable or len(c.args) != len(r.spec.params):
        return None
    return r.spec


def calls(program: ast.Program, registry: Registry) -> list[PlanCall]:
    """Every readable call of *program*, in source order (the bodies of IF, WHILE and FOR included once)."""
    binder = Binder(tuple(p.name for p in program.params))
    out: list[PlanCall] = []

    def walk(body: tuple[ast.Stmt, ...]) -> None:
        for s in body:
            if isinstance(s, ast.Call):
                spec = resolve(registry, s)
                if spec is not None:
                    out.append(PlanCall(len(out), s.span.line, s.name_span.col, s.name_span, spec,
                                        binder.bind(s, spec)))
            elif isinstance(s, ast.Assign):
                binder.assign(s)
            elif isinstance(s, ast.If):
                walk(s.then)
                walk(s.orelse)
            elif isinstance(s, (ast.While, ast.For)):
                walk(s.body)

    walk(program.body)
    return out
