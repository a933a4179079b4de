"""``somass check``: the static pass that runs before anything moves (docs/architecture.md §4; thesis §3.5).

A behavioural module's specification says what it takes and what it writes
(§3.5: "the parameters passed in and out"), so a plan can be checked against
the registry without running it:

- syntax (the parser reports every bad line);
- module and function names are known, with a did-you-mean (:mod:`difflib`);
- arity and argument kinds match the spec (a real where a location is
  expected; ``:`` applied to a real; arithmetic on a transformation);
- written (``out``/``inout``) parameters receive variables, passed by reference;
- names are defined — by the cell, by an assignment, or by a written
  parameter of an earlier call — before they are read;
- ``.END`` comes last and ``.PROGRAM`` first (the parser checks these);
- no reserved word is used as a name.

Semantic rules run once the syntax is clean, so one typo does not cascade
into a page of undefined names.
"""
from __future__ import annotations

import difflib
from collections import defaultdict
from pathlib import Path
from typing import Mapping

from somass.lang import ast
from somass.lang.builtins import CONSTANTS, FUNCTIONS, KEYWORDS, RESERVED, function
from somass.lang.cellnames import CellNames, load_cell_names, default_cell_path
from somass.lang.errors import Diagnostic, PlanError, Span
from somass.lang.limits import MAX_DIAGNOSTICS
from somass.lang.parser import parse, split_lines
from somass.lang.source import decode_plan, read_plan
from somass.registry import Kind, Mode, Registry, default_registry

_KIND_WORD = {Kind.REAL: "a real", Kind.TRANSFORM: "a transformation", Kind.SYMBOL: "a symbol",
              Kind.VALUE: "an internal value", Kind.HANDLE: "a handle (on something a module saw)"}

#: A name whose kind is not known statically (a ``.PROGRAM`` parameter).
ANY = None


#: Names a did-you-mean compares against at most, whatever the size of the symbol table (a plan's
#: own ~40 names are all within it).
MAX_SUGGEST_CANDIDATES = 200
#: How far a candidate's length may be from the misspelt name's to be looked at.
SUGGEST_LENGTH_SLACK = 3
#: Names up to this long are indexed by their one-letter deletions (so every name one edit away
#: is found directly); longer names only by length.  Bounds the index to ~16 entries a name.
SUGGEST_INDEXED_LENGTH = 16
#: Entries the deletion index may hold in all (~40 MB), however many names a plan defines.
SUGGEST_INDEX_ENTRIES = 500_000


def _close(name: str, candidates) -> str:
    """A did-you-mean suffix (names compare case-insensitively; the hint keeps the candidate's spelling)."""
    by_lower = {c.lower(): c for c in candidates}
    hit = difflib.get_close_matches(name.lower(), list(by_lower), n=1, cutoff=0.5)
    return f"; did you mean '{by_lower[hit[0]]}'?" if hit else ""


def _deletions(key: str) -> set[str]:
    return {key[:i] + key[i + 1:] for i in range(len(key))} | {key}


class _Env(dict):
    """The symbol table (lower-case name -> kind), indexed for did-you-mean and for the symbol list.

    Two indices keep a suggestion's cost bounded however many names the plan
    defines, so checking stays linear in the plan: every name (of at most
    :data:`SUGGEST_INDEXED_LENGTH`) under each of its one-letter deletions,
    which finds every name one insertion, deletion, substitution or swap
    away (the "symmetric delete" index of spelling correctors); and names by
    (first letter, length) and by length for the rest.  At most
    :data:`MAX_SUGGEST_CANDIDATES` are handed to :mod:`difflib`.
    """

    def __init__(self, items=()):
        super().__init__()
        self._by_deletion: dict[str, list[str]] = defaultdict(list)
        self._entries = 0
        self._by_first_len: dict[tuple[str, int], list[str]] = defaultdict(list)
        self._by_len: dict[int, list[str]] = defaultdict(list)
        self._symbols: set[str] = set()
        for k, v in dict(items).items():
            self[k] = v

    def __setitem__(self, key: str, kind) -> None:
        if key not in self:
            if len(key) <= SUGGEST_INDEXED_LENGTH and self._entries < SUGGEST_INDEX_ENTRIES:
                for d in _deletions(key):
                    self._by_deletion[d].append(key)
                    self._entries += 1
            self._by_first_len[key[:1], len(key)].append(key)
            self._by_len[len(key)].append(key)
        (self._symbols.add if kind is Kind.SYMBOL else self._symbols.discard)(key)
        super().__setitem__(key, kind)

    def setdefault(self, key: str, kind=None):
        if key not in self:
            self[key] = kind
        return self[key]

    def symbols(self, at_most: int = 8) -> list[str]:
        return sorted(self._symbols)[:at_most]

    def candidates(self, name: str) -> list[str]:
        """Names worth comparing with *name*: one edit away first, then same first letter and nearby length."""
        q = name.lower()
        out: list[str] = []
        seen: set[str] = set()
        offsets = sorted(range(-SUGGEST_LENGTH_SLACK, SUGGEST_LENGTH_SLACK + 1), key=abs)
        near = [self._by_deletion.get(d, ()) for d in sorted(_deletions(q[:SUGGEST_INDEXED_LENGTH + 1]))]
        for buckets in (near,
                        [self._by_first_len.get((q[:1], len(q) + d), ()) for d in offsets],
                        [self._by_len.get(len(q) + d, ()) for d in offsets]):
            for bucket in buckets:
                for c in bucket[:MAX_SUGGEST_CANDIDATES]:
                    if c not in seen:
                        seen.add(c)
                        out.append(c)
                        if len(out) >= MAX_SUGGEST_CANDIDATES:
                            return out
        return out


class _TooMany(Exception):
    """Raised when the checker has reported :data:`MAX_DIAGNOSTICS` problems: it stops there."""


class Checker:
    """Checks one parsed plan against a registry and the cell's names."""

    def __init__(self, program: ast.Program, registry: Registry, names: Mapping[str, Kind], lines: list[str]):
        self.program = program
        self.registry = registry
        self.env: _Env = _Env({k.lower(): v for k, v in names.items()})
        self.lines = lines
        self.diags: list[Diagnostic] = []

    # --- reporting -----------------------------------------------------------
    def error(self, span: Span, msg: str) -> None:
        if len(self.diags) >= MAX_DIAGNOSTICS:
            self.diags.append(Diagnostic(self.program.path, span, f"too many problems: checking stopped after "
                                                                  f"{MAX_DIAGNOSTICS}", self._source(span)))
            raise _TooMany()
        self.diags.append(Diagnostic(self.program.path, span, msg, self._source(span)))

    def _source(self, span: Span) -> str:
        return self.lines[span.line - 1] if 0 < span.line <= len(self.lines) else ""

    def run(self) -> list[Diagnostic]:
        try:
            for p in self.program.params:
                if self._reserved(p):
                    continue
                self.env[p.name.lower()] = ANY
            self.block(self.program.body)
        except _TooMany:
            pass
        return self.diags

    def _reserved(self, var: ast.Var) -> bool:
        up = var.name.upper()
        if up in RESERVED:
            what = "a function" if up in FUNCTIONS else "a constant" if up in CONSTANTS else "a keyword"
            self.error(var.span, f"'{var.name}' is a reserved word ({what}) and cannot be used as a name")
            return True
        return False

    # --- statements ----------------------------------------------------------
    def block(self, body: tuple[ast.Stmt, ...]) -> None:
        for s in body:
            self.stmt(s)

    def stmt(self, s: ast.Stmt) -> None:
        if isinstance(s, ast.Call):
            self.call(s)
        elif isinstance(s, ast.Assign):
            kind = self.expr(s.value)
            if not self._reserved(s.target):
                self.env[s.target.name.lower()] = kind
        elif isinstance(s, ast.If):
            self.cond(s.cond)
            self.block(s.then)
            self.block(s.orelse)
        elif isinstance(s, ast.While):
            self.cond(s.cond)
            self.block(s.body)
        elif isinstance(s, ast.For):
            for e, what in ((s.start, "start"), (s.stop, "bound"), (s.step, "step")):
                if e is not None:
                    self.want(e, Kind.REAL, f"the FOR loop's {what}")
            if not self._reserved(s.var):
                self.env[s.var.name.lower()] = Kind.REAL
            self.block(s.body)
        else:  # pragma: no cover - the parser makes no other statements
            raise AssertionError(f"unknown statement {type(s).__name__}")

    def call(self, c: ast.Call) -> None:
        reg = self.registry.lookup(c.name)
        if reg is None:
            self.error(c.name_span, self.registry.unknown_message(c.name))
            for a in c.args:
                self.expr(a)
            return
        spec = reg.spec
        if not spec.plan_callable:
            self.error(c.name_span, f"'{spec.plan_name}' is a ground module (it takes internal values) "
                                    "and cannot be called from a plan")
            return
        if len(c.args) != len(spec.params):
            names = ", ".join(p.name for p in spec.params)
            n = len(spec.params)
            self.error(c.span, f"'{spec.plan_name}' takes {n} argument{'s' if n != 1 else ''} "
                               f"({names}), but {len(c.args)} {'is' if len(c.args) == 1 else 'are'} given")
            # No argument checks against a mismatched list (they would cascade); variables passed in
            # a written position are still taken as defined, so later lines are not blamed too.
            for p, a in zip(spec.params, c.args):
                if p.written and isinstance(a, ast.Var) and a.name.upper() not in RESERVED:
                    self.env.setdefault(a.name.lower(), p.kind)
            return
        defines: list[tuple[str, Kind]] = []
        for i, (p, a) in enumerate(zip(spec.params, c.args), start=1):
            what = f"argument {i} of '{spec.plan_name}' ({p.name})"
            if p.written:
                if not isinstance(a, ast.Var):
                    self.error(a.span, f"{what} is written by the module, so it needs a variable "
                                       "(passed by reference), not an expression")
                    self.expr(a)
                    continue
                if self._reserved(a):
                    continue
                if p.mode is Mode.INOUT:
                    self.want(a, p.kind, what)
                defines.append((a.name.lower(), p.kind))
                continue
            if p.kind is Kind.SYMBOL:
                k = self.expr(a)
                if k is not ANY and k is not Kind.SYMBOL:
                    syms = self.env.symbols()
                    hint = f" such as {', '.join(syms)}" if syms else ""
                    self.error(a.span, f"{what} must be a symbol{hint}, not {_KIND_WORD.get(k, 'that')}")
                continue
            self.want(a, p.kind, what)
        for name, kind in defines:
            self.env[name] = kind

    # --- expressions -----------------------------------------------------------
    def want(self, e: ast.Expr, kind: Kind, what: str) -> None:
        k = self.expr(e)
        if k is ANY or k is kind:
            return
        if kind is Kind.REAL and k is Kind.SYMBOL:
            return  # a cell constant used as a number is fine where a number is wanted
        self.error(e.span, f"{what} must be {_KIND_WORD[kind]}, not {_KIND_WORD.get(k, 'that')}")

    def cond(self, c) -> None:
        if isinstance(c, ast.BoolOp):
            self.cond(c.left)
            self.cond(c.right)
        elif isinstance(c, ast.Not):
            self.cond(c.operand)
        elif isinstance(c, ast.Compare):
            self.want(c.left, Kind.REAL, f"the left side of '{c.op}'")
            self.want(c.right, Kind.REAL, f"the right side of '{c.op}'")
        else:
            self.want(c, Kind.REAL, "a condition")

    def expr(self, e) -> Kind | None:
        if isinstance(e, ast.Num):
            return Kind.REAL
        if isinstance(e, ast.Var):
            return self.var(e)
        if isinstance(e, ast.Func):
            return self.func(e)
        if isinstance(e, ast.Unary):
            self.want(e.operand, Kind.REAL, f"the operand of unary '{e.op}'")
            return Kind.REAL
        if isinstance(e, ast.BinOp):
            if e.op == ":":
                for side, sub in (("left", e.left), ("right", e.right)):
                    k = self.expr(sub)
                    if k is not ANY and k is not Kind.TRANSFORM:
                        self.error(sub.span, f"':' composes transformations, but its {side} operand is "
                                             f"{_KIND_WORD.get(k, 'not one')}")
                return Kind.TRANSFORM
            for side, sub in (("left", e.left), ("right", e.right)):
                k = self.expr(sub)
                if k is Kind.TRANSFORM:
                    self.error(sub.span, f"'{e.op}' needs numbers, but its {side} operand is a transformation "
                                         "(compose transformations with ':')")
            return Kind.REAL
        if isinstance(e, (ast.Compare, ast.BoolOp, ast.Not)):
            self.cond(e)
            return Kind.REAL
        raise AssertionError(f"unknown expression {type(e).__name__}")  # pragma: no cover

    def var(self, v: ast.Var) -> Kind | None:
        up = v.name.upper()
        if up in CONSTANTS:
            return CONSTANTS[up][0]
        if up in FUNCTIONS:
            b = FUNCTIONS[up]
            self.error(v.span, f"'{v.name}' is a function: write {b.name}(…) with {len(b.params)} argument(s)")
            return b.result
        if up in KEYWORDS:
            self.error(v.span, f"'{v.name}' is a reserved word and cannot be used as a name")
            return ANY
        key = v.name.lower()
        if key not in self.env:
            self.error(v.span, f"undefined name '{v.name}' (not in the cell, not assigned, not written by "
                               f"an earlier call){_close(v.name, self.env.candidates(v.name) + list(CONSTANTS))}")
            self.env[key] = ANY  # report each undefined name once
            return ANY
        return self.env[key]

    def func(self, f: ast.Func) -> Kind | None:
        b = function(f.name)
        if b is None:
            if self.registry.lookup(f.name) is not None:
                self.error(f.name_span, f"'{f.name}' is a module, not a function: call it with "
                                        f"'CALL {f.name}(…)' on its own line")
            else:
                self.error(f.name_span, f"unknown function '{f.name}'{_close(f.name, FUNCTIONS)}")
            for a in f.args:
                self.expr(a)
            return ANY
        if len(f.args) != len(b.params):
            n = len(b.params)
            self.error(f.span, f"{b.name} takes {n} argument{'s' if n != 1 else ''}, but {len(f.args)} "
                               f"{'is' if len(f.args) == 1 else 'are'} given")
            for a in f.args:
                self.expr(a)
            return b.result
        for i, (k, a) in enumerate(zip(b.params, f.args), start=1):
            self.want(a, k, f"argument {i} of {b.name}")
        return b.result


def check_program(program: ast.Program, lines: list[str], registry: Registry | None = None,
                  names: CellNames | Mapping[str, Kind] | None = None, world: bool = False) -> list[Diagnostic]:
    """Semantic diagnostics of a parsed plan (empty when it is clean).

    With *world*, a clean plan is also walked for the world its calls assume
    (:mod:`somass.lang.world_check`): its unmet preconditions are warnings.
    """
    registry = registry if registry is not None else default_registry()
    if names is None:
        names = load_cell_names(default_cell_path())
    kinds = names.kinds() if isinstance(names, CellNames) else dict(names)
    diags = Checker(program, registry, kinds, lines).run()
    if world and not diags:
        from somass.lang.world_check import world_diagnostics

        diags = world_diagnostics(program, lines, registry)
    return diags


def check_text(text: str, path: str = "<plan>", registry: Registry | None = None,
               names: CellNames | Mapping[str, Kind] | None = None, world: bool = False) -> list[Diagnostic]:
    """Every diagnostic of a plan given as text: syntax first; semantics when the syntax is clean."""
    try:
        program = parse(text, path)
    except PlanError as e:
        return list(e.diagnostics)
    return check_program(program, split_lines(text), registry, names, world)


def check_bytes(data: bytes, path: str = "<plan>", registry: Registry | None = None,
                names: CellNames | Mapping[str, Kind] | None = None) -> list[Diagnostic]:
    try:
        text = decode_plan(data, path)
    except PlanError as e:
        return list(e.diagnostics)
    return check_text(text, path, registry, names)


def check_file(path: str | Path, registry: Registry | None = None,
               names: CellNames | Mapping[str, Kind] | None = None, world: bool = False) -> list[Diagnostic]:
    """Every diagnostic of a plan file (unreadable, binary, too large and empty files included)."""
    try:
        text = read_plan(path)
    except PlanError as e:
        return list(e.diagnostics)
    return check_text(text, str(path), registry, names, world)


def load_checked(path: str | Path, registry: Registry | None = None,
                 names: CellNames | Mapping[str, Kind] | None = None) -> ast.Program:
    """Read, parse and check a plan, raising :class:`PlanError` with every problem; what ``somass run`` uses."""
    text = read_plan(path)
    program = parse(text, str(path))
    diags = check_program(program, split_lines(text), registry, names)
    if diags:
        raise PlanError(diags)
    return program
