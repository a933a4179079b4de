"""Every registered module against its specification (thesis §3.5; docs/architecture.md §7, §10).

One parametrised test per property over the whole registry, so a module added
to any family is checked without touching this file: the spec is complete,
the implementation's signature is the declared parameters, the plan spelling
and the Python name agree, and ``uses`` is exactly what the source calls
through ``ctx.call`` (each entry registered).
"""
import ast
import inspect
import textwrap
import types
from pathlib import Path

import pytest

from somass.registry import ModuleSpec, canonical, default_registry

REGISTRY = default_registry()
NAMES = sorted(s.name for s in REGISTRY)


def _calls(fn, seen=None) -> tuple[set[str], bool]:
    """(the ctx.call targets in *fn* and the private helpers it calls, whether any raises ModuleFailure).

    Helpers are followed when they are plain functions of the module packages (not registered
    modules: a registered module is reached only through ctx.call).
    """
    seen = set() if seen is None else seen
    if fn in seen:
        return set(), False
    seen.add(fn)
    tree = ast.parse(textwrap.dedent(inspect.getsource(fn)))
    targets, raises = set(), False
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "ModuleFailure":
            raises = True
        if not isinstance(node, ast.Call):
            continue
        f = node.func
        if isinstance(f, ast.Attribute) and f.attr == "call" and isinstance(f.value, ast.Name) and f.value.id == "ctx":
            assert node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str), \
                f"{fn.__qualname__}: ctx.call's first argument must be a literal module name"
            targets.add(node.args[0].value)
            continue
        helper = None
        if isinstance(f, ast.Name):
            helper = fn.__globals__.get(f.id)
        elif isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name):
            owner = fn.__globals__.get(f.value.id)
            helper = getattr(owner, f.attr, None) if isinstance(owner, types.ModuleType) else None
        if (isinstance(helper, types.FunctionType) and helper.__module__.startswith("somass.modules")
                and not isinstance(getattr(helper, "spec", None), ModuleSpec)):
            t, r = _calls(helper, seen)
            targets |= t
            raises = raises or r
    return targets, raises


@pytest.mark.parametrize("name", NAMES)
def test_spec_is_complete(name):
    spec = REGISTRY.spec(name)
    spec.validate()
    assert spec.objective.strip() and spec.section.strip() and spec.family
    if spec.level == "task":
        assert spec.plan_callable, f"{name}: a task module takes plan values only"
        assert spec.failures, f"{name}: a task module says how it fails"
    _, raises = _calls(REGISTRY.impl(name))
    if raises:
        assert spec.failures, f"{name} raises ModuleFailure but declares no failures"


@pytest.mark.parametrize("name", NAMES)
def test_signature_follows_the_declared_params(name):
    reg = REGISTRY.lookup(name)
    sig = inspect.signature(reg.impl)
    assert list(sig.parameters) == ["ctx"] + [p.name for p in reg.spec.params]
    assert all(p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD for p in sig.parameters.values())


@pytest.mark.parametrize("name", NAMES)
def test_plan_spelling_and_python_name_agree(name):
    reg = REGISTRY.lookup(name)
    assert reg.impl.__name__ == reg.spec.python_name == reg.spec.plan_name == name.replace("-", "_")
    assert canonical(reg.impl.__name__) == name
    assert REGISTRY.lookup(reg.spec.plan_name) is reg and REGISTRY.lookup(name.upper()) is reg
    assert reg.impl.__module__.startswith("somass.modules.")


@pytest.mark.parametrize("name", NAMES)
def test_uses_resolve_and_are_what_the_source_calls(name):
    spec = REGISTRY.spec(name)
    unresolved = [u for u in spec.uses if u not in REGISTRY]
    assert not unresolved, f"{name} uses unregistered {unresolved}"
    targets, _ = _calls(REGISTRY.impl(name))
    assert {canonical(t) for t in targets} <= set(spec.uses), \
        f"{name} calls {sorted(set(map(canonical, targets)) - set(spec.uses))} without declaring them"
    assert set(spec.uses) <= {canonical(t) for t in targets}, \
        f"{name} declares {sorted(set(spec.uses) - set(map(canonical, targets)))} but never calls them"
    assert len(set(spec.uses)) == len(spec.uses)


def test_the_registry_holds_every_module_declared_under_somass_modules():
    """Read from the source, independently of discovery: every ``@behaviour("name", …)`` under somass/modules."""
    import somass.modules

    declared = set()
    for path in Path(somass.modules.__file__).parent.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef):
                for d in node.decorator_list:
                    if isinstance(d, ast.Call) and getattr(d.func, "id", None) == "behaviour":
                        declared.add(d.args[0].value)
    assert declared == set(NAMES)
    assert {"somass", "single", "vision"} <= {s.family for s in REGISTRY}
    assert {"reach", "zget", "find-part", "get-blocks"} <= declared
