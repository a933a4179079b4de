"""The planner's rules one by one (§4.1.2 stages 2–4, figure 4-3), as tables."""
from __future__ import annotations

import pytest

from somass.planner.padding import pads
from somass.planner.regrasp import Table, com_inside, double_snap_ok, reachable, valid_grasp
from somass.planner.sequence import order, put_grasps, resting_stable

MARGIN = 2 / 30


@pytest.mark.parametrize("state,grasp,snap", [
    ({(0, 0, 0), (0, 0, -1)}, True, True),                  # a column below the grasped cube
    ({(0, 0, 0), (0, 0, 1)}, False, False),                 # a cube on the wrist side
    ({(0, 0, 0), (0, 1, 0)}, False, False),                 # a cube where a finger goes
    ({(0, 0, 0), (1, 0, 0), (1, 0, -1)}, True, False),      # zed-like: one snap only (zpick)
    ({(0, 0, 0), (0, 1, -1), (0, 0, -1)}, True, True),      # under a finger, one level down: fine
])
def test_grasp_validity(state, grasp, snap):
    assert valid_grasp(frozenset(state)) is grasp
    assert double_snap_ok(frozenset(state)) is snap


@pytest.mark.parametrize("com,squares,inside", [
    ((0.0, 0.0), [(-0.5, -0.5, 0.5, 0.5)], True),
    ((0.45, 0.0), [(-0.5, -0.5, 0.5, 0.5)], False),          # within the square but not by the margin
    ((1.0, 0.0), [(-0.5, -0.5, 0.5, 0.5), (1.5, -0.5, 2.5, 0.5)], True),   # between two supports: the hull counts
    ((0.5, 0.0), [(-0.5, -0.5, 0.5, 0.5)], False),           # on the edge tips
])
def test_centre_of_mass_rule(com, squares, inside):
    assert com_inside(com, squares, MARGIN) is inside


TABLE = Table(25 / 30, 25 / 30, MARGIN)    # the 50 mm regrasp table, cube 30 mm


@pytest.mark.parametrize("cells,stable", [
    ({(0, 0, 0), (0, 0, 1)}, True),
    ({(0, 0, 0), (1, 0, 0)}, True),           # overhangs, but the centre of mass (x = 0.5) is over the table
    ({(1, 0, 0), (2, 0, 0), (1, 1, 0)}, False),   # mostly off the table: centre of mass beyond its edge
    ({(0, 0, 0), (1, 0, 1)}, False),          # centre of mass right over its only support's edge
    ({(0, 0, 0), (1, 0, 1), (0, 0, 1)}, True),
    ({(2, 0, 0)}, False),                      # off the table
])
def test_regrasp_table_stability(cells, stable):
    assert TABLE.stable(frozenset(cells)) is stable


@pytest.mark.parametrize("cube,palm,ok", [
    ((0, 0, 0), (1, 0, 0), False),    # bottom cube at the table's centre: the wrist would hit the table
    ((1, 0, 0), (1, 0, 0), True),     # bottom cube over the +x edge, wrist outside
    ((1, 0, 0), (-1, 0, 0), False),   # same cube, wrist over the table
    ((0, 0, 1), (1, 0, 0), True),     # not a bottom cube: above the table top
    ((0, 0, 0), (0, 0, 1), True),     # a vertical grasp
])
def test_side_grasp_reach(cube, palm, ok):
    assert TABLE.side_reachable(cube, palm) is ok


@pytest.mark.parametrize("cells,placed,stable", [
    ([(0, 0, 0), (1, 0, 0)], set(), True),
    ([(0, 0, 1), (1, 0, 1)], {(0, 0, 0)}, False),              # resting on one end only
    ([(0, 0, 1), (1, 0, 1)], {(0, 0, 0), (1, 0, 0)}, True),
    ([(0, 0, 1), (1, 0, 1), (2, 0, 1)], {(1, 0, 0)}, True),    # balanced on the middle
])
def test_resting_stable(cells, placed, stable):
    assert resting_stable(cells, placed, MARGIN) is stable


@pytest.mark.parametrize("cells_of,expected", [
    # an overhang: the cube under it must be there first
    ({"A": ((0, 0, 1), (1, 0, 1), (1, 0, 0)), "B": ((0, 0, 0),)}, ["B", "A"]),
    # the top rule: the low part first, the tall one after
    ({"A": ((0, 0, 0), (0, 0, 1)), "B": ((2, 0, 0),)}, ["B", "A"]),
    # no support below its centre of mass ever: no order
    ({"A": ((0, 0, 1), (1, 0, 1), (2, 0, 1), (3, 0, 1)), "B": ((0, 0, 0),)}, None),
])
def test_order(cells_of, expected):
    steps = order(cells_of, MARGIN, None)
    assert (None if steps is None else [s.part for s in steps]) == expected


@pytest.mark.parametrize("q_yaws,expected", [
    ((0, -90, 90, 180), ["P", "Q"]),   # Q can be taken across y, clear of P: lowest-first order stands
    ((-90, 90), ["Q", "P"]),           # Q only across x: its fingers would land on P, so Q must go first
])
def test_order_needs_finger_clearance(q_yaws, expected):
    cells_of = {"P": ((0, 0, 0), (2, 0, 0)), "Q": ((1, 0, 0),)}
    allowed = {"P": (0, -90, 90, 180), "Q": q_yaws}
    steps = order(cells_of, MARGIN, lambda p: [g for g in put_grasps(cells_of[p]) if g.yaw in allowed[p]])
    assert [s.part for s in steps] == expected
    placed: set = set()
    for s in steps:
        assert not set(s.grasp.fingers) & placed
        placed |= set(cells_of[s.part])


ELL = ((0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 0, 1))   # the default cell's b2, top cube (0, 0, 1)


@pytest.mark.parametrize("turn,grasped,regrasps", [
    ("RZ(90)", (0, 0, 1), 0),     # turned about the vertical: straight in
    ("RX(90)", (2, 0, 0), 1),     # on its side (flat): one zmanip
    ("RX(180)", (0, 0, 0), 2),    # upside down: two zmanips
])
def test_regrasp_depth(turn, grasped, regrasps):
    """``ell`` has no rotational symmetry, so its orientation is unambiguous; the target is built with Transform."""
    import numpy as np

    from somass.geometry import Transform

    m = np.rint(getattr(Transform, turn[:2].lower())(float(turn[3:-1])).matrix[:3, :3]).astype(int)
    target = [tuple(int(v) for v in m @ np.array(c)) for c in ELL]
    g = tuple(int(v) for v in m @ np.array(grasped))
    assert g[2] == max(c[2] for c in target)
    routes = reachable(ELL, (0, 0, 1), TABLE)
    best = None
    for yaw in (0, 90, 180, 270):
        r = np.rint(Transform.rz(-yaw).matrix[:3, :3]).astype(int)
        st = frozenset(tuple(int(v) for v in r @ (np.array(c) - np.array(g))) for c in target)
        if valid_grasp(st) and st in routes:
            n = len(routes[st].regrasps)
            best = n if best is None else min(best, n)
    assert best == regrasps


@pytest.mark.parametrize("cells_of,expected", [
    ({"P": ((0, 0, 0),), "Q": ((1, 0, 0),)}, {"P": (0, 0), "Q": (1, 0)}),
    ({"P": ((0, 0, 0),), "Q": ((1, 0, 0),), "R": ((2, 0, 0), (2, 1, 0))}, {"P": (0, 0), "Q": (1, 0), "R": (2, 0)}),
    ({"P": ((0, 0, 0), (0, 1, 0)), "Q": ((1, 1, 0), (1, 0, 0))}, {"P": (0, 0), "Q": (1, 0)}),
    ({"P": ((0, 0, 0),), "Q": ((0, 1, 0),)}, {"P": (0, 0), "Q": (0, 1)}),
    ({"P": ((0, 0, 0), (2, 0, 0)), "Q": ((1, 0, 0),)}, None),     # interleaved along x
])
def test_padding(cells_of, expected):
    assert pads(cells_of) == expected
