"""Walking a plan with the world its calls leave behind: what each call assumes, and who established it (§7.2).

"The reliability of the whole assembly comes from the ability to arrange for
the assumptions of all modules to be true" (§7.2).  Each module's
specification says which world facts it requires, ensures and breaks
(:mod:`somass.analysis.facts`); walking a plan from the start with the facts
the calls before have left true shows, for every call, which earlier call
each precondition depends on (a dependency through the world, §7.2:
``zget`` relies on ``zpatget``), and which preconditions nothing establishes.

The walk is static: a fact about a location is followed through the
location variable it is about (:mod:`somass.analysis.plan`); an argument
that names no location the walk can follow is not checked.  A precondition found unmet is
reported once and then assumed, so one missing call is not blamed again at
every later call that needs the same fact.  After an
``IF`` only what both branches leave true holds; after a loop only what held
before and still holds after one pass.  A *given* fact holds from the start
for every location until a module breaks it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from somass.analysis.facts import IMPLICIT_PART, Fact
from somass.analysis.plan import Binder, PlanCall, resolve
from somass.lang import ast
from somass.registry import Registry

#: The key of a fact about the world: its name and the location it is about (None for a 0-ary fact).
Key = tuple[str, "str | None"]


@dataclass(frozen=True)
class Source:
    """Who made a fact true (or false): a call at a line, or the cell's setup at the start."""

    module: str
    line: int
    assumed: bool = False   #: unmet where it was first needed, and assumed from there on (not a dependency)

    @property
    def given(self) -> bool:
        return self.line == 0

    def __str__(self) -> str:
        return "the cell's setup" if self.given else f"{self.module} (line {self.line})"


GIVEN = Source("the cell", 0)


@dataclass(frozen=True)
class Dependency:
    """A call's precondition, and the call before it that established it (a dependency through the world)."""

    source: Source
    call: PlanCall
    fact: str


@dataclass(frozen=True)
class Missing:
    """A precondition of a call that nothing before it establishes; *broken_by* is who left it false, if anyone."""

    call: PlanCall
    fact: str
    broken_by: Source | None

    def message(self) -> str:
        who = self.call.module
        if self.broken_by is not None:
            return (f"{who} assumes {self.fact}; {self.broken_by} left it false and nothing after it, before "
                    f"line {self.call.line}, establishes it again")
        return f"{who} assumes {self.fact}; nothing before line {self.call.line} establishes it"


@dataclass
class _State:
    held: dict[Key, Source] = field(default_factory=dict)
    broken: dict[Key, Source] = field(default_factory=dict)

    def copy(self) -> "_State":
        return _State(dict(self.held), dict(self.broken))

    def holds(self, f: Fact, key: Key) -> Source | None:
        if key in self.held:
            return self.held[key]
        if f.kind.given and key not in self.broken:
            return GIVEN
        return None

    def meet(self, other: "_State") -> "_State":
        """What holds after either of two paths: the facts both leave true."""
        held = {k: v for k, v in self.held.items() if k in other.held}
        broken = {**other.broken, **self.broken}
        return _State(held, broken)


@dataclass(frozen=True)
class Walk:
    """The outcome of walking one plan: its calls, the world dependencies, and the unmet preconditions."""

    calls: tuple[PlanCall, ...]
    dependencies: tuple[Dependency, ...]
    missing: tuple[Missing, ...]


def _key(f: Fact, binding: dict[str, str | None]) -> tuple[bool, Key]:
    """(whether the walk can follow the fact at this call, its key)."""
    if f.arg is None:
        return True, (f.name, None)
    if f.arg == IMPLICIT_PART:
        return False, (f.name, None)
    subject = binding.get(f.arg)
    return subject is not None, (f.name, subject)


def walk(program: ast.Program, registry: Registry) -> Walk:
    """Walk *program* from its start with the facts its calls establish and break."""
    binder = Binder(tuple(p.name for p in program.params))
    calls: list[PlanCall] = []
    deps: list[Dependency] = []
    missing: list[Missing] = []

    def call(s: ast.Call, st: _State) -> None:
        spec = resolve(registry, s)
        if spec is None:          # the checker reports it; nothing to walk
            return
        c = PlanCall(len(calls), s.span.line, s.name_span.col, s.name_span, spec, binder.bind(s, spec))
        calls.append(c)
        b = c.binding()
        for f in spec.facts("requires"):
            ok, key = _key(f, b)
            if not ok:
                continue
            src = st.holds(f, key)
            text = f.bound(key[1])
            if src is None:
                missing.append(Missing(c, text, st.broken.get(key)))
                st.held[key] = Source(spec.name, c.line, assumed=True)   # reported once: assumed from here on
            elif not src.assumed:
                deps.append(Dependency(src, c, text))
        here = Source(spec.name, c.line)
        for f in spec.facts("breaks"):
            ok, key = _key(f, b)
            if ok:
                st.held.pop(key, None)
                st.broken[key] = here
        for f in spec.facts("ensures"):
            ok, key = _key(f, b)
            if ok:
                st.held[key] = here
                st.broken.pop(key, None)

    def block(body: tuple[ast.Stmt, ...], st: _State) -> _State:
        for s in body:
            if isinstance(s, ast.Call):
                call(s, st)
            elif isinstance(s, ast.Assign):
                target = binder.assign(s)
                if binder.alias.get(target) == target:    # a new location of its own: nothing is known of it
                    for k in [k for k in st.held if k[1] == target]:
                        del st.held[k]
            elif isinstance(s, ast.If):
                st = block(s.then, st.copy()).meet(block(s.orelse, st.copy()))
            elif isinstance(s, (ast.While, ast.For)):
                st = st.meet(block(s.body, st.copy()))
        return st

    block(program.body, _State())
    return Walk(tuple(calls), tuple(deps), tuple(missing))
