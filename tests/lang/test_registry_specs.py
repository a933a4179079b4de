"""The registered specifications of plan56's modules and reach; invalid specs fail at registration."""
import inspect

import pytest

from somass.context import Context
from somass.devices import Cell, MissingDevice
from somass.geometry import Transform
from somass.registry import (Kind, Mode, ModuleFailure, ModuleSpec, NotImplementedYet, Ref, Registry, SpecError,
                             behaviour, default_registry, param)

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


def _plan_args(spec, box):
    """Plausible plan arguments for *spec*: a location, 1.0, the symbol drop; Refs into *box* for written ones."""
    args = []
    for p in spec.params:
        v = {Kind.TRANSFORM: Transform.xyz_rz(0.0, 300.0, 0.0, 0.0), Kind.REAL: 1.0, Kind.SYMBOL: "drop"}[p.kind]
        if p.written:
            box[p.name] = v
            args.append(Ref(p.name, lambda n=p.name: box[n], lambda x, n=p.name: box.__setitem__(n, x)))
        else:
            args.append(v)
    return args


#: What each plan module does on a cell with no devices at all: a module that moves fails by name.
DEVICELESS = [
    ("sinit", ModuleFailure, "sinit: the cell has no arm with a gripper"),
    ("zpatget", ModuleFailure, "zpatget: the cell has no arm with a gripper"),
    ("zget", ModuleFailure, "zget: the cell has no arm with a gripper"),
    ("zpick", ModuleFailure, "zpick: the cell has no arm with a gripper"),
    ("zmanip", ModuleFailure, "zmanip: the cell has no arm with a gripper"),
    ("zput", ModuleFailure, "zput: the cell has no arm with a gripper"),
    ("reach", MissingDevice, "has no manipulator arm"),
]


@pytest.mark.parametrize("name, error, fragment", DEVICELESS)
def test_modules_fail_by_name_without_their_devices(name, error, fragment):
    reg = default_registry().lookup(name)
    with pytest.raises(error) as ei:
        reg.impl(Context(Cell(clock=None, hand=None, gripper=None)), *_plan_args(reg.spec, {}))
    assert fragment in str(ei.value)
    assert not isinstance(ei.value, NotImplementedYet)


def test_zjustz_needs_no_device_and_sets_the_height():
    box = {}
    reg = default_registry().lookup("zjustz")
    reg.impl(Context(Cell(clock=None, hand=None, gripper=None)), *_plan_args(reg.spec, box))
    assert box["loc"].position == (0.0, 300.0, 30.0)     # one cube up (n = 1, cube 30 mm)


def test_every_expected_module_is_in_the_deviceless_table_or_computes():
    assert {n for n, _, _ in DEVICELESS} | {"zjustz", "zpcalc"} == set(EXPECTED)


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
