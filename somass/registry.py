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
import re
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Callable, Iterator


class Kind(str, Enum):
    """What a parameter holds."""

    REAL = "real"            #: a number (mm, degrees or cube units, as the spec's doc says)
    TRANSFORM = "transform"  #: a transformation / location (mm, degrees)
    SYMBOL = "symbol"        #: a named constant of the cell, such as ``drop``
    VALUE = "value"          #: an internal value (an image, an edge): ground modules only, never from a plan


PLAN_KINDS = frozenset({Kind.REAL, Kind.TRANSFORM, Kind.SYMBOL})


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
    """A behavioural module found one of its assumptions broken (DESIGN §7).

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


#: Filled by the ``@behaviour`` decorators of the module families when
#: :func:`default_registry` imports them.  Nothing is registered at import of
#: this file.
_DEFAULT = Registry()

#: The module families, imported on demand.  Each family file registers its
#: modules with ``@behaviour`` into the default registry.
FAMILIES: tuple[str, ...] = (
    "somass.modules.sensorless",
    "somass.modules.single",
    "somass.vision.ground",
)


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
    registry: Registry | None = None,
) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Register a behavioural module with its declared specification.

    The implementation is called as ``impl(ctx, *args)``: *ctx* is the
    :class:`somass.context.Context` (devices and the cell's constants), and
    *args* follow ``params`` in order — values for ``in`` parameters,
    :class:`Ref` objects for ``out``/``inout`` ones.
    """

    def deco(fn: Callable[..., Any]) -> Callable[..., Any]:
        spec = ModuleSpec(
            name=name, objective=objective, params=tuple(params), assumptions=tuple(assumptions),
            uses=tuple(uses), failures=tuple(failures), section=section,
            family=family or fn.__module__.rsplit(".", 1)[-1], level=level, returns=returns,
        )
        (registry if registry is not None else _DEFAULT).register(spec, fn)
        fn.spec = spec  # type: ignore[attr-defined]
        return fn

    return deco


def default_registry() -> Registry:
    """The registry with every module family loaded."""
    import importlib

    for fam in FAMILIES:
        try:
            importlib.import_module(fam)
        except ModuleNotFoundError as exc:
            if exc.name != fam:
                raise
    return _DEFAULT
