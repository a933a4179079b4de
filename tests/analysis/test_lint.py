"""The catalogue lint (thesis §7.1, §7.7): unresolved uses, rings, Noun-Verb-Object, never called, unestablished facts."""
import pytest

from somass.analysis.lint import lint, naming
from somass.registry import Registry, behaviour, default_registry


def test_a_planted_unresolved_uses_is_found():
    reg = Registry()
    behaviour("hand-move-above", objective="servo", uses=("hand-move-tracc",), registry=reg)(lambda ctx: None)
    found = [(f.rule, f.subject, f.detail) for f in lint(reg, ["hand-move-above"])]
    assert found == [("unresolved uses", "hand-move-above", "uses 'hand-move-tracc', which is not registered")]


def test_a_planted_ring_and_an_unestablished_fact_are_found():
    reg = Registry()
    behaviour("head-follow", objective="a", uses=("head-centre",), requires=("J-valid",), registry=reg)(
        lambda ctx: None)
    behaviour("head-centre", objective="b", uses=("head-follow",), registry=reg)(lambda ctx: None)
    rules = {(f.rule, f.subject) for f in lint(reg)}
    assert ("ring of uses", "head-centre") in rules
    assert ("unestablished fact", "head-follow") in rules


@pytest.mark.parametrize("name,family,why", [
    ("hand-move-above", "single", None),
    ("reach", "single", None),
    ("get-two-blocks", "vision", None),
    ("head-look-down", "single", None),
    ("meeting", "single", "'meeting' is not a verb; the thesis's own name (appendix A)"),
    ("head-vertical", "active", "'vertical' is not a verb after the agent; the thesis's own name (appendix A)"),
    ("hand-sideways", "single", "'sideways' is not a verb after the agent"),
    ("hand", "single", "a noun alone: no verb"),
    ("zget", "somass", "'zget' is not a verb; a SOMASS name (Malcolm 1987), older than the convention"),
])
def test_noun_verb_object(name, family, why):
    assert naming(name, family) == why


def test_the_registry_lint_over_the_bundled_plans():
    reg = default_registry()
    called = ["sinit", "zjustz", "zpcalc", "zpatget", "zget", "zput", "zmanip", "zpick", "reach"]
    found = lint(reg, called)
    assert [f for f in found if f.rule in ("unresolved uses", "ring of uses", "unestablished fact")] == []
    never = {f.subject for f in found if f.rule == "never called"}
    assert {"get-two-blocks", "get-vertical-edges"} <= never         # chapter 6, which uses them, is not built
    used = {u for s in reg for u in s.uses}
    assert never.isdisjoint(used | set(called)) and "get-blocks" not in never
    naming_ = {f.subject for f in found if f.rule == "Noun-Verb-Object"}
    assert {"meeting", "zget", "sinit"} <= naming_ and "hand-move-above" not in naming_
