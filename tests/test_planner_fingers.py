"""Finger gaps (thesis §4.1.2: parts "have adequate space between them for the part acquiring operation").

Where a put grasp's finger goes between the grasped cube and a placed cube,
padding leaves a finger gap on that face; the order needing fewest is
chosen; the padded build is checked again in millimetres (room.py).
"""
from __future__ import annotations

import pytest

from somass.planner.cellfile import CellFileError, default_cell_path, load_planner_cell, planner_cell_from_toml
from somass.planner.padding import finger_constraints, gaps_for, pads
from somass.planner.room import room
from somass.planner.sequence import Step, order, put_grasps

MARGIN = 2 / 30
ROW = {"A": ((0, 0, 0),), "B": ((1, 0, 0),), "C": ((2, 0, 0),)}


@pytest.fixture(scope="module")
def cell():
    return load_planner_cell(default_cell_path())


def across_x(cells):
    """Grasps closing along x only (hand yaw ±90): the fingers go where the row's neighbours are."""
    return [g for g in put_grasps(cells) if g.yaw in (-90, 90)]


def test_default_finger_gap(cell):
    # the open jaw's finger: 60/2 + 8 mm from the grasped cube's centre, its face 15 mm; 3 mm clearance
    assert cell.finger_gap == pytest.approx(60 / 2 + 8 - 15 + 3)
    assert gaps_for(cell.finger_gap, cell.gap) == 13


@pytest.mark.parametrize("hand,gap", [({"open_width": 40.0}, 16.0), ({"finger_thickness": 4.0}, 22.0), ({}, 26.0)])
def test_finger_gap_follows_the_hand(cell, hand, gap):
    import tomllib

    data = tomllib.loads(default_cell_path().read_text())
    data["hand"] = {**data.get("hand", {}), **hand}
    assert planner_cell_from_toml(data).finger_gap == pytest.approx(gap)


@pytest.mark.parametrize("hand,field", [({"open_width": 20.0}, "hand.open_width"),
                                        ({"finger_thickness": "x"}, "hand.finger_thickness")])
def test_bad_hand_named(hand, field):
    import tomllib

    data = tomllib.loads(default_cell_path().read_text())
    data["hand"] = {**data.get("hand", {}), **hand}
    with pytest.raises(CellFileError, match=f"error: field {field}: "):
        planner_cell_from_toml(data)


def test_row_strict_has_no_order_finger_gaps_do():
    grasps = lambda p: across_x(ROW[p])  # noqa: E731
    assert order(ROW, MARGIN, grasps) is None
    steps = order(ROW, MARGIN, grasps, finger_gaps=True)
    assert [s.part for s in steps] == ["A", "B", "C"]
    cons = finger_constraints(steps, ROW, 13)
    assert sorted(cons) == [("A", "B", 0, 13), ("B", "C", 0, 13)]
    assert pads(ROW, cons) == {"A": (0, 0), "B": (13, 0), "C": (26, 0)}


def _brute_fewest(cells_of, grasps) -> int:
    """The fewest finger gaps over every order (all parts on the table, so every order is stable)."""
    from itertools import permutations

    best = None
    for perm in permutations(cells_of):
        placed, cost = set(), 0
        for p in perm:
            cost += min(sum(f in placed for f in g.fingers) for g in grasps[p])
            placed |= set(cells_of[p])
        best = cost if best is None else min(best, cost)
    return best


@pytest.mark.parametrize("cells_of,across", [
    (ROW, "ABC"),                                                         # two gaps, whatever the order
    (ROW, "B"),                                                           # none: B first, A and C across y
    ({"A": ((0, 0, 0),), "B": ((1, 0, 0),), "C": ((2, 0, 0),), "D": ((1, 1, 0),), "E": ((1, -1, 0),)}, "ABCDE"),
    ({"A": ((0, 0, 0), (0, 1, 0)), "B": ((1, 0, 0), (1, 1, 0)), "C": ((2, 0, 0),), "D": ((1, 2, 0),)}, "BCD"),
])
def test_fewest_finger_gaps(cells_of, across):
    grasps = {p: across_x(c) if p in across else put_grasps(c) for p, c in cells_of.items()}
    grasps = {p: g or put_grasps(cells_of[p]) for p, g in grasps.items()}
    steps = order(cells_of, MARGIN, lambda p: grasps[p], finger_gaps=True)
    assert len(finger_constraints(steps, cells_of, 13)) == _brute_fewest(cells_of, grasps)


@pytest.mark.parametrize("extra,expected", [
    ([("P", "Q", 0, 13)], {"P": (0, 0), "Q": (13, 0)}),          # raises the adjacency's weight
    ([("P", "Q", 1, 5)], {"P": (0, 0), "Q": (1, 5)}),            # a new edge along y
    ([("Q", "P", 0, 3)], None),                                  # against the adjacency: a cycle
])
def test_pads_with_extra(extra, expected):
    assert pads({"P": ((0, 0, 0),), "Q": ((1, 0, 0),)}, extra) == expected


def _steps(cells_of, yaws):
    return [Step(p, next(g for g in put_grasps(cells_of[p]) if g.yaw in yaws[p])) for p in cells_of]


@pytest.mark.parametrize("cells_of,yaws,shifts,problem", [
    # B taken across x beside A: 13 gaps (26 mm) give the opened finger room, 11 do not
    ({"A": ((0, 0, 0),), "B": ((1, 0, 0),)}, {"A": (0,), "B": (90,)}, {"A": (0, 0), "B": (13, 0)}, None),
    ({"A": ((0, 0, 0),), "B": ((1, 0, 0),)}, {"A": (0,), "B": (90,)}, {"A": (0, 0), "B": (11, 0)}, "finger"),
    ({"A": ((0, 0, 0),), "B": ((1, 0, 0),)}, {"A": (0,), "B": (0,)}, {"A": (0, 0), "B": (1, 0)}, None),
    # B bridged on A's top, shifted 26 mm: its centre of mass is off A
    ({"A": ((0, 0, 0),), "B": ((0, 0, 1), (1, 0, 1))}, {"A": (0,), "B": (0,)}, {"A": (0, 0), "B": (13, 0)}, "stably"),
    # B shifted 2 mm into A's cell
    ({"A": ((0, 0, 0), (1, 0, 0)), "B": ((0, 1, 0),)}, {"A": (0,), "B": (90,)}, {"A": (0, 0), "B": (0, -1)}, "meet"),
])
def test_room(cell, cells_of, yaws, shifts, problem):
    why = room(_steps(cells_of, yaws), cells_of, shifts, cell)
    assert (why is None) if problem is None else (why is not None and problem in why), why
