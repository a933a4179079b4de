"""The structured fields of a module's specification, validated when it is declared (thesis §3.5, §7)."""
import pytest

from somass.analysis.facts import FACTS, IMPLICIT_PART
from somass.registry import Registry, SpecError, behaviour, default_registry, param

REGISTRY = default_registry()


def _declare(**kw):
    reg = Registry()
    behaviour("hand-move-probe", objective="a probe", params=(param("p", "transform"),), registry=reg, **kw)(
        lambda ctx, p: None)
    return reg.spec("hand-move-probe")


BAD = [
    # field, value, fragment of the error
    ("requires", ("part-at-nominl(p)",), "unknown fact 'part-at-nominl' (not in somass.analysis.facts); "
                                         "did you mean 'part-at-nominal'?"),
    ("ensures", ("hand-empty(p)",), "fact 'hand-empty' takes no argument"),
    ("breaks", ("part-at-nominal",), "fact 'part-at-nominal' is about a location"),
    ("requires", ("part-at-nominal(q)",), "'q' is not a parameter of the module"),
    ("requires", ("part at nominal",), "is not written name or name(parameter)"),
    ("senses", ("sonar",), "unknown sensor 'sonar'"),
    ("coupling", "clossed-loop", "unknown coupling 'clossed-loop'"),
    ("coupling", ("closed-loop", "", "never"), "a closed-loop coupling states its rate and its stop condition"),
    ("coupling", ("blind", "each frame", "never"), "a blind coupling has no loop"),
    ("knows", ("a constant without a kind",), "is not written 'kind: what'"),
    ("knows", ("colour: green",), "unknown kind of prior knowledge 'colour'"),
]


@pytest.mark.parametrize("field,value,fragment", BAD, ids=[f"{b[0]}-{i}" for i, b in enumerate(BAD)])
def test_a_bad_field_is_refused_when_declared_naming_it(field, value, fragment):
    with pytest.raises(SpecError) as e:
        _declare(**{field: value})
    assert "hand-move-probe" in str(e.value)
    assert fragment in str(e.value)


def test_good_fields_are_kept_as_values():
    s = _declare(requires=("hand-empty", "part-at-nominal(p)"), breaks=("part-near-nominal(p)",),
                 knows=("height: 40 mm",), senses=("camera",), coupling=("closed-loop", "each frame", "it is there"))
    assert [str(f) for f in s.facts("requires")] == ["hand-empty", "part-at-nominal(p)"]
    assert s.facts("breaks")[0].bound("b4.get") == "part-near-nominal(b4.get)"
    assert (s.knows[0].kind, s.knows[0].what) == ("height", "40 mm")
    assert str(s.coupling) == "closed-loop, each frame, until it is there"
    assert s.as_dict()["coupling"] == {"kind": "closed-loop", "rate": "each frame", "stop": "it is there"}


@pytest.mark.parametrize("name", sorted(s.name for s in REGISTRY))
def test_every_registered_module_declares_its_coupling(name):
    s = REGISTRY.spec(name)
    assert s.coupling is not None, f"{name}: declare coupling= in its @behaviour (somass.analysis.coupling)"


@pytest.mark.parametrize("name", sorted(s.name for s in REGISTRY if s.level == "task"))
def test_a_plan_callable_modules_facts_are_about_its_own_parameters(name):
    """A plan binds a fact to the variable it passes; 'part' (the part below the hand) cannot be bound."""
    s = REGISTRY.spec(name)
    for group in ("requires", "ensures", "breaks"):
        assert all(f.arg != IMPLICIT_PART for f in s.facts(group)), (name, group)


def test_the_vocabulary_is_small_and_each_fact_is_documented():
    names = [f.name for f in FACTS]
    assert len(names) == len(set(names)) <= 20
    assert all(f.meaning and f.section.startswith("§") for f in FACTS)
    assert [f.name for f in FACTS if f.given] == ["part-near-nominal", "hand-empty"]


def test_every_fact_a_module_requires_is_established_by_some_module_or_given():
    ensured = {f.name for s in REGISTRY for f in s.facts("ensures")} | {f.name for f in FACTS if f.given}
    required = {(s.name, f.name) for s in REGISTRY for f in s.facts("requires")}
    assert {r for r in required if r[1] not in ensured} == set()
