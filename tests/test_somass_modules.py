"""The SOMASS sensorless modules on the simulated cell (thesis §4.1.3, §7.2).

Each module's objective is checked against the truth over seeded
disturbances; a part beyond zpatget's range makes the next module fail with
its named assumption, never a crash.
"""
from __future__ import annotations

import pytest

from sim.cell import build
from somass.context import Context
from somass.geometry import Transform
from somass.modules import sensorless as m
from somass.registry import ModuleFailure, Ref, default_registry
from somass.data import default_cell

RZ = Transform.rz
#: plan56's sweep arguments, which the default cell's presentations fit (docs/module-arguments.md).
SWEEPS = {"b1": (RZ(90), -0.5, 1.5, RZ(0), -0.5, 0.5), "b2": (RZ(90), -0.5, 2.5, RZ(0), -0.5, 0.5),
          "b3": (RZ(90), -1.5, 1.5, RZ(0), -0.5, 0.5), "b4": (RZ(90), -1.5, 0.5, RZ(0), -1.5, 0.5),
          "b5": (RZ(90), -1.5, 0.5, RZ(0), -1.5, 0.5), "b6": (RZ(90), -0.5, 1.5, RZ(0), -0.5, 0.5),
          "b7": (RZ(90), -1.5, 0.5, RZ(0), -0.5, 1.5)}


def _cell(seed, disturbance=None):
    c = build(default_cell(), seed, disturbance=disturbance, cameras=False)
    return c, Context(c.devices)


def _ref(value=None):
    box = {"v": value}
    return Ref("x", lambda: box["v"], lambda v: box.__setitem__("v", v)), box


def _expected(c, name):
    """Where zpatget's objective puts the part: its bottom layer's high faces on hi·c (both passes)."""
    a = SWEEPS[name]
    p = c.world.parts[name]
    loc = c.locations[f"{name}.get"]
    bottom = [q for q in p.cells if q[2] == 0]
    return (loc.position[0] + a[2] * 30.0 - (max(q[0] for q in bottom) + 0.5) * p.cube,
            loc.position[1] + a[5] * 30.0 - (max(q[1] for q in bottom) + 0.5) * p.cube)


def test_every_module_is_registered_with_its_spec():
    reg = default_registry()
    for name in ("sinit", "zjustz", "zpcalc", "zpatget", "zget", "zpick", "zmanip", "zput"):
        spec = reg.spec(name)
        assert spec.objective and spec.section and spec.family == "somass"
        assert "NotImplementedYet" not in repr(reg.impl(name).__code__.co_names)


@pytest.mark.parametrize("n,z", [(2, 60.0), (3, 90.0), (1.5, 45.0)])
def test_zjustz_sets_the_grasp_height(n, z):
    c, ctx = _cell(0)
    ref, box = _ref(Transform.xyz_rz(10.0, 20.0, 5.0, 30.0))
    m.zjustz(ctx, ref, n)
    assert box["v"].position == pytest.approx((10.0, 20.0, z)) and box["v"].yaw == pytest.approx(30.0)


def test_zjustz_refuses_a_non_positive_height():
    c, ctx = _cell(0)
    ref, _ = _ref(Transform.identity())
    with pytest.raises(ModuleFailure, match="zjustz"):
        m.zjustz(ctx, ref, 0)


@pytest.mark.parametrize("x,y,padx,pady,want", [
    (1, -1, 4.0, 0.0, (34.0, 170.0)), (-1, 1, 0.0, 0.0, (-30.0, 230.0)), (0, 1, 2.0, 6.0, (2.0, 236.0)),
])
def test_zpcalc_writes_its_location_by_reference(x, y, padx, pady, want):
    c, ctx = _cell(0)
    ref, box = _ref()
    m.zpcalc(ctx, c.locations["centre"], ref, x, y, padx, pady, 1.0)
    assert box["v"].position[:2] == pytest.approx(want) and box["v"].position[2] == 0.0


@pytest.mark.parametrize("y,row,height", [(-1.2, -1.0, 2), (1.2, 1.0, 2), (1.3, 1.0, 3), (1.5, 1.0, 5),
                                          (1.0, 1.0, 0), (-1.0, -1.0, 0), (0.0, 0.0, 0), (2.0, 2.0, 0)])
def test_zpcalc_reads_y_as_row_dot_height(y, row, height):
    """plan56's -1.2 / 1.2 / 1.3 / 1.5: front or back row, grasp height 2, 2, 3, 5 cubes."""
    assert m.split_row_height(y) == (row, height)
    c, ctx = _cell(0)
    ref, box = _ref()
    m.zpcalc(ctx, c.locations["centre"], ref, 0, y, 0.0, 0.0, 1.0)
    assert box["v"].position[1:] == pytest.approx((200.0 + 30.0 * row, 30.0 * height))


def test_zpcalc_refuses_a_y_that_is_not_row_dot_height():
    c, ctx = _cell(0)
    ref, _ = _ref()
    with pytest.raises(ModuleFailure, match="zpcalc"):
        m.zpcalc(ctx, c.locations["centre"], ref, 0, 1.25, 0.0, 0.0, 1.0)


def test_sinit_opens_lifts_and_raises_the_hand():
    c, ctx = _cell(0)
    m.sinit(ctx)
    assert c.devices.hand.here().position[2] == pytest.approx(m.SAFE_Z)
    assert c.world.jaw_width == pytest.approx(c.spec.hand.open_width) and not c.devices.edge.down


@pytest.mark.parametrize("seed,name", [(s, n) for s in (1, 2) for n in sorted(SWEEPS)])
def test_zpatget_puts_the_part_in_a_known_place(seed, name):
    """±30 mm, ±15°: the thesis's §4.7 disturbances; the part ends within a millimetre, square."""
    c, ctx = _cell(seed, (30.0, 15.0))
    m.zpatget(ctx, c.locations[f"{name}.get"], *SWEEPS[name])
    p = c.world.parts[name]
    ex, ey = _expected(c, name)
    assert abs(p.x - ex) < 1.0 and abs(p.y - ey) < 1.0
    assert abs(p.yaw) < 1.0
    assert not [e for e in c.world.events if e.kind == "topple"]


@pytest.mark.parametrize("seed", [4, 7])
def test_zpatget_copes_with_forty_degrees_for_a_bar(seed):
    c, ctx = _cell(seed, (30.0, 40.0))
    m.zpatget(ctx, c.locations["b2.get"], *SWEEPS["b2"])
    p = c.world.parts["b2"]
    ex, ey = _expected(c, "b2")
    assert abs(p.x - ex) < 1.0 and abs(p.y - ey) < 1.0 and abs(p.yaw) < 1.0


def _disturb(c, name, dx, dy, dyaw):
    """Put *name* at its nominal get moved by (dx, dy) mm and turned by dyaw degrees."""
    w = c.world
    p = w.parts[name]
    loc = c.locations[f"{name}.get"]
    w._remove_body(name)
    x, y, _ = loc.apply((dx, dy, 0.0))
    p.x, p.y, p.yaw = float(x), float(y), loc.yaw + dyaw
    w._drop(p, "placed")


@pytest.mark.parametrize("name,dx,dy,dyaw", [
    # corners of the ±30 mm / ±40° range where the old sweeps squared the L bottom against its diagonal
    ("b4", -30, -30, -20), ("b4", -30, 30, 40), ("b4", -30, 0, 40), ("b5", 30, -30, 40), ("b5", 0, 0, 40),
    ("b5", 30, -30, -40), ("b7", 30, 30, -40), ("b7", -30, 30, -40), ("b7", 30, 30, 30), ("b7", 30, -30, 40),
])
def test_zpatget_squares_an_l_bottomed_part_from_forty_degrees(name, dx, dy, dyaw):
    c, ctx = _cell(1, (0.0, 0.0))
    _disturb(c, name, dx, dy, dyaw)
    m.zpatget(ctx, c.locations[f"{name}.get"], *SWEEPS[name])
    p = c.world.parts[name]
    ex, ey = _expected(c, name)
    assert abs(p.x - ex) < 1.0 and abs(p.y - ey) < 1.0 and abs(p.yaw) < 1.0, (p.x - ex, p.y - ey, p.yaw)
    assert not [e for e in c.world.events if e.kind == "topple"]


@pytest.mark.parametrize("r1,r2,first", [
    ((-45.0, 15.0), (-45.0, 15.0), [(1, 1.0, 60.0), (0, 1.0, 60.0), (1, 1.0, 60.0), (1, -1.0, 0.0), (0, -1.0, 0.0)]),
    ((-45.0, 15.0), (-15.0, 45.0), [(1, -1.0, 60.0), (0, 1.0, 60.0), (1, -1.0, 60.0), (1, 1.0, 0.0), (0, -1.0, 0.0)]),
    ((-15.0, 75.0), (-15.0, 15.0), [(1, -1.0, 0.0), (1, 1.0, 0.0)]),     # a bar: broadside first
])
def test_the_sweep_program_pushes_the_grasp_cube_faces_first(r1, r2, first):
    prog = m._sweep_program(r1, r2, 30.0)
    assert [(k, s, push) for k, s, push, _ in prog[:len(first)]] == first
    assert [(k, s) for k, s, _, _ in prog[-4:]] == [(0, -1.0), (0, 1.0), (1, -1.0), (1, 1.0)]   # figure 4-6


@pytest.mark.parametrize("seed,name,pick", [(3, "b4", m.zget), (5, "b1", m.zget), (3, "b6", m.zpick)])
def test_zget_and_zpick_hold_the_grasped_cube_centred(seed, name, pick):
    c, ctx = _cell(seed, (30.0, 15.0))
    loc = c.locations[f"{name}.get"]
    m.zpatget(ctx, loc, *SWEEPS[name])
    pick(ctx, loc)
    w = c.world
    assert w.held == name and c.devices.gripper.holding
    # The grasped cube (0, 0, 1) sits at the tool point: centred in both axes after the double snap.
    p = w.parts[name]
    held = w.held_pose() @ Transform.trans(0.0, 0.0, p.cube)
    hand = w.hand_pose
    d = (hand.inverse() @ held).position
    assert abs(d[1]) < 0.3                 # along the jaw: the snap
    assert abs(d[0]) < (0.6 if pick is m.zget else 1.5)  # across: the second snap (zget only)
    assert c.devices.hand.here().position[2] == pytest.approx(m.SAFE_Z)


@pytest.mark.parametrize("name,dx,dy,dyaw", [("b4", 0.0, 0.0, 70.0), ("b1", 110.0, 0.0, 0.0), ("b2", -100.0, 0.0, 0.0)])
def test_beyond_zpatgets_range_zget_fails_with_its_named_assumption(name, dx, dy, dyaw):
    c, ctx = _cell(1, (0.0, 0.0))
    w = c.world
    p = w.parts[name]
    w._remove_body(name)
    p.x, p.y, p.yaw = p.x + dx, p.y + dy, p.yaw + dyaw
    w._drop(p, "placed")
    loc = c.locations[f"{name}.get"]
    m.zpatget(ctx, loc, *SWEEPS[name])
    with pytest.raises(ModuleFailure) as exc:
        m.zget(ctx, loc)
    assert exc.value.module == "zget" and "not under the fingers" in str(exc.value)


def test_zput_with_an_empty_hand_fails_by_name():
    c, ctx = _cell(0)
    with pytest.raises(ModuleFailure, match="zput: the hand is empty"):
        m.zput(ctx, c.locations["centre"])


def test_zput_drops_the_part_onto_its_support_at_the_place():
    c, ctx = _cell(2, (20.0, 10.0))
    loc = c.locations["b4.get"]
    m.zpatget(ctx, loc, *SWEEPS["b4"])
    m.zget(ctx, loc)
    put = c.locations["centre"] @ Transform.trans(30.0, -36.0, 0.0)
    m.zput(ctx, put)
    w = c.world
    assert w.held is None and not c.devices.gripper.holding
    p = w.parts["b4"]
    assert p.bottom == pytest.approx(0.0, abs=1e-6)
    top = w.part_pose("b4") @ Transform.trans(0.0, 0.0, p.cube)   # the grasped cube
    assert top.position[:2] == pytest.approx(put.position[:2], abs=0.8)
    assert c.devices.hand.here().position[2] == pytest.approx(m.SAFE_Z)


def test_zput_refuses_to_let_go_on_top_of_something():
    """A known put height (here 2 cubes) with a part already in the way: stopped high, the part is kept."""
    c, ctx = _cell(2, (20.0, 10.0))
    loc = c.locations["b4.get"]
    m.zpatget(ctx, loc, *SWEEPS["b4"])
    m.zget(ctx, loc)
    b1 = c.locations["b1.get"]    # b1 still lies there: its top is 2 cubes up
    put = b1 @ Transform.trans(0.0, 0.0, 0.0)
    with pytest.raises(ModuleFailure, match="zput: the part was stopped .* above its place"):
        m.zput(ctx, put)
    assert c.world.held == "b4" and not [e for e in c.world.events if e.kind == "topple"]


def test_zmanip_regrasps_through_the_table():
    """plan56's left (b5), read the V+ way: side put on the table, vertical pick-up of the same cube."""
    c, ctx = _cell(3, (30.0, 15.0))
    loc = c.locations["b5.get"]
    m.zpatget(ctx, loc, *SWEEPS["b5"])
    m.zget(ctx, loc)
    table = c.locations["table"]
    m.zmanip(ctx, table, RZ(180) @ Transform.ry(-90), 1, 0, 2, RZ(0), 0, 0, 2)
    w = c.world
    assert w.held == "b5" and c.devices.gripper.holding
    kinds = [e.kind for e in w.events]
    assert "topple" not in kinds and kinds.count("release") >= 3
    # The part was turned over: it is no longer in its presentation.
    assert sorted(w.parts["b5"].cells) != sorted(c.spec.parts["b5"].cubes)


def test_zmanip_with_an_empty_hand_fails_by_name():
    c, ctx = _cell(0)
    with pytest.raises(ModuleFailure, match="zmanip: the hand is empty"):
        m.zmanip(ctx, c.locations["table"], RZ(0), 0, 0, 2, RZ(0), 0, 0, 2)
