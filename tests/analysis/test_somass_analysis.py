"""§7.2's findings for SOMASS's pick-and-place, and reach substituted for zpatget, computed from the registry."""
from somass.analysis.report import analyse_plan
from somass.analysis.thesis import SOMASS_PICK_AND_PLACE
from somass.lang.parser import parse
from somass.registry import default_registry

REG = default_registry()


def plan(text):
    return analyse_plan(parse(text, "p72.txt"), REG)


def test_only_zpatget_and_zget_share_a_parameter_b1_get():
    p = plan(SOMASS_PICK_AND_PLACE)
    talk = [(s.location, s.modules) for s in p.shared if s.communicates]
    assert talk == [("b1.get", ("zpatget", "zget"))]
    assert [(u.line, u.mode) for u in p.shared[0].uses] == [(2, "in"), (3, "in")]


def test_zget_relies_on_zpatget_and_zmanip_and_zput_on_the_part_in_hand():
    links = {(x.source, x.target, x.fact) for x in plan(SOMASS_PICK_AND_PLACE).links}
    assert links == {("zpatget", "zget", "part-at-nominal(b1.get)"),
                     ("zget", "zmanip", "part-in-hand"),
                     ("zmanip", "zput", "part-in-hand")}


def test_the_fragment_assumes_what_the_rest_of_a_plan_establishes():
    """§7.2's four calls leave one assumption to the calls before them: zpcalc's gaps round the place.
    (The empty hand zpatget assumes is how the cell starts.)"""
    assert [(m.call.module, m.fact) for m in plan(SOMASS_PICK_AND_PLACE).missing] == [
        ("zput", "gaps-around(b1.put)")]


def test_zmanips_assumptions():
    """§7.2: zmanip assumes the part in the hand with the right orientation, and stable during the regrasp."""
    s = REG.spec("zmanip")
    assert s.requires == ("part-in-hand",) and s.ensures == ("part-in-hand",) and s.breaks == ()
    assert any("orientation the planner expects" in a for a in s.assumptions)
    assert any("stable" in a and "regrasp" in a for a in s.assumptions)
    assert s.coupling.kind == "blind"


def test_reach_in_zpatgets_place_breaks_none_of_zgets_assumptions():
    """§7.2: "Because reach doesn't break any assumptions of zget ... its substitution doesn't affect other modules"."""
    text = SOMASS_PICK_AND_PLACE.replace("CALL zpatget(b1.get, RZ(90), -0.5,1.5, RZ(0), -0.5,0.5)", "CALL reach(b1.get)")
    a, b = plan(SOMASS_PICK_AND_PLACE), plan(text)
    assert [(m.call.module, m.fact) for m in b.missing] == [("zput", "gaps-around(b1.put)")]
    zget = set(REG.spec("zget").requires)
    assert {str(f) for f in REG.spec("reach").facts("breaks")} & {f.replace("loc", "p") for f in zget} == set()
    assert ({(x.target, x.fact) for x in b.links} == {(x.target, x.fact) for x in a.links})
    assert [s.modules for s in b.shared if s.communicates] == [("reach", "zget")]
    assert b.shared[0].uses[0].mode == "inout"      # reach updates b1.get for zget (§7.3)


def test_inside_reach_each_child_is_handed_the_world_the_next_assumes():
    """§7.3: meeting → head-follow-hand-to (the camera sees the hand) → find-part and hand-approach (the hand
    above the part, the camera aimed at it); the empty hand is reach's own precondition."""
    text = SOMASS_PICK_AND_PLACE.replace("CALL zpatget(b1.get, RZ(90), -0.5,1.5, RZ(0), -0.5,0.5)", "CALL reach(b1.get)")
    (i,) = plan(text).inside
    assert i.module == "reach" and i.unmet == ()
    got = {(x.source, x.target, x.fact) for x in i.links}
    assert got == {("(its caller)", "meeting", "hand-empty"), ("meeting", "head-follow-hand-to", "camera-sees-hand"),
                   ("(its caller)", "find-part", "hand-empty"), ("head-follow-hand-to", "find-part", "hand-above"),
                   ("head-follow-hand-to", "find-part", "camera-aimed-at"),
                   ("(its caller)", "hand-approach", "hand-empty"),
                   ("head-follow-hand-to", "hand-approach", "hand-above"),
                   ("head-follow-hand-to", "hand-approach", "camera-aimed-at")}


def test_reuse_across_families():
    from somass.analysis.reuse import reuse

    rows = {r.module: (r.status, r.detail) for r in reuse(REG)}
    for name, want in [("find-moving", ("reused unchanged", "by single modules")),
                       ("take-picture", ("reused unchanged", "by single modules")),
                       ("hand-move-track-improve", ("modified", "a variant of hand-move-track")),
                       ("hand-move-above-stereo", ("modified", "a variant of hand-move-above")),
                       ("find-hand-stereo", ("modified", "a variant of find-hand")),
                       ("hand-move-above", ("new", "")), ("zget", ("new", ""))]:
        assert rows[name] == want, name
