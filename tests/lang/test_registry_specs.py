"""The registered specifications of plan56's modules and reach; invalid specs fail at registration."""
import inspect

import pytest

from somass.registry import (Kind, Mode, ModuleSpec, NotImplementedYet, Registry, SpecError, behaviour,
                             default_registry, param)

EXPECTED = {
    "sinit": [],
    "zjustz": [("transform", "inout"), ("real", "in")],
    "zpcalc": [("transform", "in"), ("transform", "out"), ("real", "in"), ("real", "in"), ("real", "in"),
               ("real", "in"), ("symbol", "in")],
    "zpatget": [("transform", "in"), ("transform", "in"), ("real", "in"), ("real", "in"),
                ("transform", "in"), ("real", "in"), ("real", "in")],
    "zget": [("transform", "in")],
    "zpick": [("transform", "in")],
    "zmanip": [("transform", "in"), ("transform", "in"), ("real", "in"), ("real", "in"), ("real", "in"),
               ("transform", "in"), ("real", "in"), ("real", "in"), ("real", "in")],
    "zput": [("transform", "in")],
    "reach": [("transform", "inout")],
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_spec_parameters(name):
    spec = default_registry().spec(name)
    assert [(p.kind.value, p.mode.value) for p in spec.params] == EXPECTED[name]
    assert spec.objective and spec.section and spec.assumptions and spec.failures
    assert spec.level == "task" and spec.plan_callable


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_implementation_signature_follows_the_spec(name):
    reg = default_registry().lookup(name)
    names = list(inspect.signature(reg.impl).parameters)
    assert names == ["ctx"] + [p.name for p in reg.spec.params]


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_unimplemented_modules_say_so(name):
    reg = default_registry().lookup(name)
    n = len(reg.spec.params)
    try:
        reg.impl(None, *([None] * n))
    except NotImplementedYet as e:
        assert e.module == name and "not implemented yet" in str(e)
    except Exception:
        pass  # a real implementation has landed and rejects our dummy arguments: fine
    else:
        pytest.fail(f"{name} pretended to succeed on dummy arguments")


def test_reach_uses_the_single_camera_modules():
    assert default_registry().spec("reach").uses == ("meeting", "head-follow-hand-to", "find-part", "hand-approach")


def _spec(**kw):
    base = dict(name="hand-move", objective="move")
    base.update(kw)
    return ModuleSpec(**base)


@pytest.mark.parametrize("spec,fragment", [
    (_spec(name="Hand_Move"), "lower-case words"),
    (_spec(objective=" "), "objective is missing"),
    (_spec(params=(param("a", "real"), param("a", "real"))), "declared twice"),
    (_spec(params=("a",)), "is not a Param"),
    (_spec(uses=("Find_Part",)), "catalogue spelling"),
    (_spec(level="middle"), "level must be"),
])
def test_invalid_specs_fail_at_registration(spec, fragment):
    with pytest.raises(SpecError) as ei:
        Registry().register(spec, lambda ctx: None)
    assert fragment in str(ei.value)


def test_duplicate_registration_and_bad_kind():
    reg = Registry()
    behaviour("hand-move", objective="move", registry=reg)(lambda ctx: None)
    with pytest.raises(SpecError, match="registered twice"):
        behaviour("hand-move", objective="move", registry=reg)(lambda ctx: None)
    with pytest.raises(SpecError, match="parameter 'p'"):
        param("p", "location")


def test_lookup_accepts_plan_spelling_and_suggests():
    reg = default_registry()
    assert reg.lookup("ZGET").spec.name == "zget"
    assert reg.suggest("zgte") == "zget"
    assert Kind("transform") is Kind.TRANSFORM and Mode("inout") is Mode.INOUT
