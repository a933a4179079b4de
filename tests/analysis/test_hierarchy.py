"""The hierarchy and its levels from the registry, against appendix A.3 and figure 7-5 (thesis §7.7)."""
import pytest

from somass.analysis.hierarchy import CycleError, children, compare, levels, program_hierarchy
from somass.analysis.thesis import A3
from somass.registry import Registry, behaviour, default_registry

REG = default_registry()
LEVELS = levels(REG)

#: Where ours differs from A.3's single-camera hierarchy, for modules both have, and why.
DEVIATIONS = {
    ("find-part", "find-hand"): "thesis only",       # find-part takes the two pictures itself: it needs them, not
    ("find-part", "get-blocks"): "thesis only",      # just the fingertips, to see the part with the fingers out of it
    ("hand-move-track", "hand-move"): "thesis only",  # the move is a device motion inside hand-move-track-improve
    ("hand-move-track", "find-fingertips"): "indirect",    # via hand-move-track-improve (§7.6)
    ("hand-move-track", "camera-track-tips"): "indirect",  # via hand-move-track-improve (§7.6)
    ("find-hand", "close-fingers"): "thesis only",    # the single-camera modules work the fingers on the gripper
    ("find-hand", "open-fingers"): "thesis only",     # device; the stereo family registers them as motions
}


def test_reach_has_appendix_a3s_children_in_its_order():
    assert children(REG)["reach"] == dict(A3["single camera"])["reach"]


def test_the_reach_hierarchy_equals_a3_for_the_modules_we_have_but_for_the_stated_deviations():
    edges = compare(REG, A3["single camera"])
    thesis = [e for e in edges if e.status != "ours only"]
    assert {(e.parent, e.child): e.status for e in thesis if e.status != "both"} == DEVIATIONS
    # every other A.3 edge between registered modules is ours too
    assert len([e for e in thesis if e.status == "both"]) == 24
    # every module A.3's single-camera program names is registered (close- and open-fingers by the stereo family)
    named = {x for p, cs in A3["single camera"] for x in (p, *cs)}
    assert sorted(n for n in named if n not in REG) == []


def test_a_program_hierarchy_lists_each_non_ground_module_once_from_the_plans_calls():
    rows = program_hierarchy(REG, ["sinit", "reach", "zget"])
    names = [m for m, _ in rows]
    assert names[0] == "reach" and len(names) == len(set(names))
    assert all(kids for _, kids in rows) and "zget" not in names and "sinit" not in names


@pytest.mark.parametrize("name,level", [
    ("hand-move", 0), ("take-picture", 0), ("zget", 0), ("find-hand-marker", 0), ("get-blocks", 0),
    ("head-follow", 1), ("find-hand", 1), ("get-two-blocks", 1), ("head-look-down", 1),
    ("hand-move-track-improve", 2), ("hand-move-track", 3), ("hand-move-above", 4),
])
def test_levels_of_figure_7_5(name, level):
    assert LEVELS[name] == level


@pytest.mark.parametrize("name", sorted(LEVELS))
def test_a_level_is_0_for_ground_else_one_more_than_the_highest_child(name):
    kids = children(REG)[name]
    assert LEVELS[name] == (0 if not kids else 1 + max(LEVELS[k] for k in kids))


def test_reach_is_the_top():
    assert LEVELS["reach"] == max(LEVELS.values()) == 1 + max(LEVELS[k] for k in children(REG)["reach"])


def test_a_ring_of_uses_has_no_level():
    reg = Registry()
    behaviour("hand-move-a", objective="a", uses=("hand-move-b",), registry=reg)(lambda ctx: None)
    behaviour("hand-move-b", objective="b", uses=("hand-move-a",), registry=reg)(lambda ctx: None)
    with pytest.raises(CycleError):
        levels(reg)
