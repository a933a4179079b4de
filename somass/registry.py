"""Behavioural-module specifications and their registration (thesis §3.5, appendix A).

The thesis characterises a behavioural module by "a clearly stated objective,
what it assumes other modules guarantee, the parameters passed in and out"
(§3.5).  Here that characterisation is data: every module is registered with a
:class:`ModuleSpec`, the registry validates it when it is registered, the
static checker (``somass check``) checks plans against it, the interpreter
dispatches ``CALL`` statements through it, and ``somass modules`` prints the
catalogue from it.

Modules keep their thesis names.  The plan spelling is the catalogue's
(``hand-move-above``); because ``-`` is subtraction in the plan language, a
plan writes ``hand_move_above`` and the registry treats ``_`` and ``-`` alike.
"""
from __future__ import annotations

import difflib
import importlib
import pkgutil
import re
import sys
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Callable, Iterator

from somass.analysis.coupling import Coupling, CouplingError, check_sensor
from somass.analysis.facts import Fact, FactError, parse_fact
from somass.analysis.prior import Prior, PriorError


class Kind(str, Enum):
    """What a parameter holds."""

    REAL = "real"            #: a number (mm, degrees or cube units, as the spec's doc says)
    TRANSFORM = "transform"  #: a transformation / location (mm, degrees)
    SYMBOL = "symbol"        #: a named constant of the cell, such as ``drop``
    VALUE = "value"          #: an internal value (an image, an edge): ground modules only, never from a plan
    HANDLE = "handle"        #: an opaque handle on something a module saw (chapter 5's blocks, §7.4): not a location


PLAN_KINDS = frozenset({Kind.REAL, Kind.TRANSFORM, Kind.SYMBOL, Kind.HANDLE})


class Handle:
    """An opaque value one module writes into a plan variable for another to read (``Kind.HANDLE``).

    ``get-three-blocks`` hands ``pick`` the blocks it saw as image-space
    handles, not locations: nothing in the plan knows where a block is in
    the world (§5.1, §7.4).  A plan can only pass a handle on; ``somass
    check`` refuses one where a location is wanted, and a location where a
    handle is.  Subclasses carry what their modules need.
    """

    __slots__ = ()


class Mode(str, Enum):
    """How a parameter is passed (VAL-II: variables by reference)."""

    IN = "in"        #: read only
    OUT = "out"      #: written by reference; need not be defined before the call
    INOUT = "inout"  #: read, and may be updated by reference (``reach`` updates ``b4.get``)


@dataclass(frozen=True)
class Param:
    name: str
    kind: Kind
    mode: Mode = Mode.IN
    doc: str = ""

    @property
    def written(self) -> bool:
        return self.mode in (Mode.OUT, Mode.INOUT)


def param(name: str, kind: str, mode: str = "in", doc: str = "") -> Param:
    """Shorthand used by module files: ``param("p", "transform", "inout", "the part's location")``."""
    try:
        return Param(name, Kind(kind), Mode(mode), doc)
    except ValueError as exc:
        raise SpecError(f"parameter {name!r}: {exc}") from None


class SpecError(Exception):
    """An invalid module specification; raised when the module is registered."""


class ModuleFailure(Exception):
    """A behavioural module found one of its assumptions broken (docs/architecture.md §7).

    The message always names the module: ``find-part: no part below the hand in 3 tries``.
    """

    def __init__(self, module: str, message: str):
        super().__init__(f"{module}: {message}")
        self.module = module
        self.reason = message


class NotImplementedYet(ModuleFailure):
    """The module's specification is registered but its implementation has not landed."""

    def __init__(self, module: str):
        super().__init__(module, "not implemented yet (only its specification is registered)")


class Ref:
    """A by-reference argument: the variable a written parameter is bound to."""

    __slots__ = ("name", "_get", "_set")

    def __init__(self, name: str, get: Callable[[], Any], set: Callable[[Any], None]):
        self.name, self._get, self._set = name, get, set

    def get(self) -> Any:
        return self._get()

    def set(self, value: Any) -> None:
        self._set(value)

    def __repr__(self) -> str:
        return f"Ref({self.name})"


_NAME = re.compile(r"^[a-z][a-z0-9]*(-[a-z0-9]+)*$")


def canonical(name: str) -> str:
    """The catalogue spelling of a module name: lower case, ``_`` read as ``-``."""
    return name.lower().replace("_", "-")


@dataclass(frozen=True)
class ModuleSpec:
    """The declared specification of one behavioural module (§3.5)."""

    name: str
    objective: str
    params: tuple[Param, ...] = ()
    assumptions: tuple[str, ...] = ()
    uses: tuple[str, ...] = ()
    failures: tuple[str, ...] = ()
    section: str = ""
    family: str = ""
    level: str = "task"        #: "task" (called from plans) or "ground" (sensing/motion primitive)
    returns: str = ""          #: what a ground module returns to its caller, if anything
    # What chapter 7's analysis reads (somass.analysis): the world facts of somass.analysis.facts the
    # module assumes, establishes and leaves false, what it knows a priori, what it senses and how.
    requires: tuple[str, ...] = ()   #: preconditions: facts some module before it must have established
    ensures: tuple[str, ...] = ()    #: postconditions: facts it leaves true for the modules after it
    breaks: tuple[str, ...] = ()     #: facts it leaves false (zput releases the part)
    knows: tuple[Prior, ...] = ()    #: prior knowledge: predefined locations, heights, constants (§3.5)
    senses: tuple[str, ...] = ()     #: the sensors it reads (somass.analysis.coupling.SENSORS)
    coupling: Coupling | None = None  #: blind, sense once, closed loop (with rate and stop), perception

    @property
    def plan_name(self) -> str:
        """How a plan spells it (``hand_move_above``)."""
        return self.name.replace("-", "_")

    @property
    def python_name(self) -> str:
        return self.name.replace("-", "_")

    @property
    def plan_callable(self) -> bool:
        return all(p.kind in PLAN_KINDS for p in self.params)

    def validate(self) -> None:
        where = f"module spec {self.name!r}"
        if not isinstance(self.name, str) or not _NAME.match(self.name):
            raise SpecError(f"{where}: a name is lower-case words joined by '-' (e.g. 'hand-move-above')")
        if not self.objective or not self.objective.strip():
            raise SpecError(f"{where}: the objective is missing")
        if self.level not in ("task", "ground"):
            raise SpecError(f"{where}: level must be 'task' or 'ground', not {self.level!r}")
        seen: set[str] = set()
        for p in self.params:
            if not isinstance(p, Param):
                raise SpecError(f"{where}: parameter {p!r} is not a Param")
            if not p.name.isidentifier():
                raise SpecError(f"{where}: parameter name {p.name!r} is not an identifier")
            if p.name in seen:
                raise SpecError(f"{where}: parameter {p.name!r} is declared twice")
            seen.add(p.name)
        for group, items in (("assumptions", self.assumptions), ("uses", self.uses), ("failures", self.failures)):
            if not isinstance(items, tuple) or not all(isinstance(s, str) and s.strip() for s in items):
                raise SpecError(f"{where}: {group} must be a tuple of non-empty strings")
        for u in self.uses:
            if canonical(u) != u:
                raise SpecError(f"{where}: uses {u!r}; write the catalogue spelling {canonical(u)!r}")
        self._validate_analysis(where)

    def _validate_analysis(self, where: str) -> None:
        """The structured fields: facts from the vocabulary, known priors, sensors and coupling."""
        for group, items in (("requires", self.requires), ("ensures", self.ensures), ("breaks", self.breaks),
                             ("senses", self.senses)):
            if not isinstance(items, tuple) or not all(isinstance(s, str) for s in items):
                raise SpecError(f"{where}: {group} must be a tuple of strings")
        try:
            self.facts("requires"), self.facts("ensures"), self.facts("breaks")
            for k in self.knows:
                if not isinstance(k, Prior):
                    raise PriorError(f"prior knowledge {k!r} is not a Prior")
                k.validate()
            for sensor in self.senses:
                check_sensor(sensor)
            if self.coupling is not None:
                if not isinstance(self.coupling, Coupling):
                    raise CouplingError(f"coupling {self.coupling!r} is not a Coupling")
                self.coupling.validate()
        except (FactError, PriorError, CouplingError) as exc:
            raise SpecError(f"{where}: {exc}") from None

    def facts(self, group: str) -> tuple[Fact, ...]:
        """``requires``, ``ensures`` or ``breaks`` as :class:`~somass.analysis.facts.Fact` values."""
        names = tuple(p.name for p in self.params)
        try:
            return tuple(parse_fact(t, names) for t in getattr(self, group))
        except FactError as exc:
            raise FactError(f"{group}: {exc}") from None

    def as_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "plan_name": self.plan_name,
            "family": self.family,
            "level": self.level,
            "section": self.section,
            "objective": self.objective,
            "params": [
                {"name": p.name, "kind": p.kind.value, "mode": p.mode.value, "doc": p.doc} for p in self.params
            ],
            "assumptions": list(self.assumptions),
            "uses": list(self.uses),
            "failures": list(self.failures),
            "returns": self.returns,
            "requires": list(self.requires),
            "ensures": list(self.ensures),
            "breaks": list(self.breaks),
            "knows": [{"kind": k.kind, "what": k.what} for k in self.knows],
            "senses": list(self.senses),
            "coupling": self.coupling.as_dict() if self.coupling is not None else None,
        }


@dataclass(frozen=True)
class Registered:
    spec: ModuleSpec
    impl: Callable[..., Any]


@dataclass
class Registry:
    """Module name → specification and implementation."""

    _modules: dict[str, Registered] = field(default_factory=dict)

    def register(self, spec: ModuleSpec, impl: Callable[..., Any]) -> None:
        spec.validate()
        if spec.name in self._modules:
            raise SpecError(f"module spec {spec.name!r}: registered twice")
        self._modules[spec.name] = Registered(spec, impl)

    def __contains__(self, name: str) -> bool:
        return canonical(name) in self._modules

    def __iter__(self) -> Iterator[ModuleSpec]:
        return (r.spec for _, r in sorted(self._modules.items()))

    def __len__(self) -> int:
        return len(self._modules)

    def lookup(self, name: str) -> Registered | None:
        return self._modules.get(canonical(name))

    def spec(self, name: str) -> ModuleSpec:
        r = self.lookup(name)
        if r is None:
            raise KeyError(self.unknown_message(name))
        return r.spec

    def impl(self, name: str) -> Callable[..., Any]:
        r = self.lookup(name)
        if r is None:
            raise KeyError(self.unknown_message(name))
        return r.impl

    def suggest(self, name: str) -> str | None:
        plan_names = {r.spec.plan_name: r.spec.plan_name for r in self._modules.values()}
        close = difflib.get_close_matches(name.lower().replace("-", "_"), list(plan_names), n=1)
        return close[0] if close else None

    def unknown_message(self, name: str) -> str:
        hint = self.suggest(name)
        return f"unknown module '{name}'" + (f"; did you mean '{hint}'?" if hint else "")

    def unresolved_uses(self) -> list[tuple[str, str]]:
        """(module, used-name) pairs whose used module is not registered."""
        return [(s.name, u) for s in self for u in s.uses if u not in self._modules]


class UndeclaredCall(SpecError):
    """A module called another that its specification does not list in ``uses``.

    Not a :class:`ModuleFailure`: it is a bug in the module, not a broken
    assumption about the world, so no module may catch it and carry on.
    """

    def __init__(self, caller: str, callee: str):
        super().__init__(f"{caller}: calls '{callee}', which its specification does not declare in uses")
        self.caller, self.callee = caller, callee


class FamilyImportError(Exception):
    """A module family failed to import; the registry it belongs to cannot be built.

    Loud on purpose: a family that silently dropped out would make its modules
    "unknown" in every plan that calls them, a far more puzzling error.
    """

    def __init__(self, family: str, exc: BaseException):
        super().__init__(f"module family {family} failed to import: {type(exc).__name__}: {exc}")
        self.family, self.cause = family, exc


#: The packages whose modules are the module families.  Every module under
#: them is imported and each function decorated with ``@behaviour`` is
#: registered.  Derived from the tree, not kept as a list of families.
ROOTS: tuple[str, ...] = ("somass.modules",)

#: The attribute ``@behaviour`` puts on the function it decorates.
SPEC_ATTR = "spec"


def behaviour(
    name: str,
    *,
    objective: str,
    params: tuple[Param, ...] = (),
    assumptions: tuple[str, ...] = (),
    uses: tuple[str, ...] = (),
    failures: tuple[str, ...] = (),
    section: str = "",
    family: str = "",
    level: str = "task",
    returns: str = "",
    requires: tuple[str, ...] = (),
    ensures: tuple[str, ...] = (),
    breaks: tuple[str, ...] = (),
    knows: tuple[Prior | str, ...] = (),
    senses: tuple[str, ...] = (),
    coupling: Coupling | str | tuple[str, str, str] | None = None,
    registry: Registry | None = None,
) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Declare a behavioural module: attach its validated specification to the implementation.

    Declaring registers nothing: :func:`discover` finds the declared
    functions when it walks the families.  Only an explicit *registry* (a
    test's) is filled at once.

    The implementation is called as ``impl(ctx, *args)``: *ctx* is the
    :class:`somass.context.Context` (devices and the cell's constants), and
    *args* follow ``params`` in order — values for ``in`` parameters,
    :class:`Ref` objects for ``out``/``inout`` ones.  A module calls another
    through ``ctx.call(name, *args)``, and only those in its ``uses``.

    The analysis fields are plain data in a module file: *knows* entries as
    ``"kind: what"`` (``"height: the safe height, 200 mm"``), *coupling* as a
    kind (``"blind"``) or ``(kind, rate, stop)`` for a loop.
    """

    def deco(fn: Callable[..., Any]) -> Callable[..., Any]:
        spec = ModuleSpec(
            name=name, objective=objective, params=tuple(params), assumptions=tuple(assumptions),
            uses=tuple(uses), failures=tuple(failures), section=section,
            family=family or fn.__module__.rsplit(".", 1)[-1], level=level, returns=returns,
            requires=tuple(requires), ensures=tuple(ensures), breaks=tuple(breaks),
            knows=tuple(_prior(k, name) for k in knows), senses=tuple(senses), coupling=_coupling(coupling, name),
        )
        spec.validate()
        setattr(fn, SPEC_ATTR, spec)
        if registry is not None:
            registry.register(spec, fn)
        return fn

    return deco


def _prior(k: Prior | str, name: str) -> Prior:
    """``"kind: what"`` as a :class:`Prior` (a Prior passes through)."""
    if isinstance(k, Prior):
        return k
    kind, sep, what = k.partition(":") if isinstance(k, str) else ("", "", "")
    if not sep:
        raise SpecError(f"module spec {name!r}: prior knowledge {k!r} is not written 'kind: what'")
    return Prior(kind.strip(), what.strip())


def _coupling(c: Coupling | str | tuple[str, str, str] | None, name: str) -> Coupling | None:
    """A kind, or ``(kind, rate, stop)``, as a :class:`Coupling` (None and a Coupling pass through)."""
    if c is None or isinstance(c, Coupling):
        return c
    if isinstance(c, str):
        return Coupling(c)
    if isinstance(c, tuple) and len(c) == 3 and all(isinstance(x, str) for x in c):
        return Coupling(*c)
    raise SpecError(f"module spec {name!r}: coupling {c!r} is not a kind or (kind, rate, stop)")


def declared_in(module: Any) -> list[tuple[ModuleSpec, Callable[..., Any]]]:
    """The ``@behaviour`` functions defined in *module* (not those it imports from elsewhere)."""
    out = []
    for value in vars(module).values():
        spec = getattr(value, SPEC_ATTR, None)
        if isinstance(spec, ModuleSpec) and callable(value) and getattr(value, "__module__", None) == module.__name__:
            out.append((spec, value))
    return out


def family_modules(root: str) -> list[str]:
    """The dotted names of every module under package *root*, found by walking it (pkgutil)."""
    pkg = _import(root, root)
    names = [root]
    path = getattr(pkg, "__path__", None)
    if path is None:
        return names

    def failed(name: str) -> None:  # a subpackage that fails while pkgutil imports it to look inside
        raise FamilyImportError(name, sys.exc_info()[1] or ImportError(name))

    for info in pkgutil.walk_packages(path, root + ".", onerror=failed):
        names.append(info.name)
    return sorted(names)


def _import(name: str, family: str) -> Any:
    try:
        return importlib.import_module(name)
    except FamilyImportError:
        raise
    except Exception as exc:   # any error at import time is the family's, named as such
        raise FamilyImportError(family, exc) from exc


def discover(roots: tuple[str, ...] | None = None) -> Registry:
    """A registry of every module declared under *roots* (default :data:`ROOTS`).

    Raises :class:`FamilyImportError` naming the first family that fails to import.
    """
    reg = Registry()
    for root in ROOTS if roots is None else roots:
        for name in family_modules(root):
            for spec, fn in sorted(declared_in(_import(name, name)), key=lambda t: t[0].name):
                reg.register(spec, fn)
    return reg


_DEFAULT: Registry | None = None


def default_registry() -> Registry:
    """The registry of every module family under :data:`ROOTS`, discovered on first use and kept.

    A failed discovery is not kept, so it fails again, loudly, on every call.
    """
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = discover()
    return _DEFAULT


def reset_default_registry() -> None:
    """Forget the discovered registry (a test that changes :data:`ROOTS` calls this before and after)."""
    global _DEFAULT
    _DEFAULT = None
