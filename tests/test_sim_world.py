"""The physical half of the cell: contact, snaps, topples, errors, determinism, cell files, scoring."""
from __future__ import annotations

import math

import numpy as np
import pytest

from sim.adept import AdeptArm, AdeptErrors, AdeptGripper, SweepEdge, decompose
from sim.cell import build
from sim.cellfile import CellError, load
from sim.config import RegraspTable
from sim.part import ROTATIONS, Part, split_rotation
from sim.score import Target, score
from sim.seeds import stream
from sim.world import World, levels_mask
from somass.geometry import Transform
from somass.data import default_cell

BAR = ((0, 0, 0), (1, 0, 0))          # two cubes along x
ELL = ((0, 0, 0), (1, 0, 0), (0, 0, 1))


def _world(cells, x=0.0, y=300.0, yaw=0.0, cube=30.0, regrasp=None, seed=1):
    p = Part("p", "test", cube, cells, x=x, y=y, z=cube / 2, yaw=yaw)
    w = World({"p": p}, regrasp=regrasp)
    arm = AdeptArm(w, stream(seed, "adept"))
    return w, p, arm, AdeptGripper(w, stream(seed, "gripper")), SweepEdge(w)


def test_24_orientations_and_split():
    assert len({r.tobytes() for r in ROTATIONS}) == 24
    for q in ROTATIONS:
        m = Transform.rz(33.0).matrix[:3, :3] @ q
        q2, yaw, tilt = split_rotation(m)
        # The split is unique only up to a turn about z taken from Q into the yaw.
        assert np.allclose(Transform.rz(yaw).matrix[:3, :3] @ q2, m) and tilt == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("lo,hi,want", [(1, 21, 0b1), (37, 107, 0b1110), (0, 30, 0b1), (28, 32, 0), (-5, 0, 0)])
def test_levels_mask(lo, hi, want):
    assert levels_mask(lo, hi, 30.0) == want


@pytest.mark.parametrize("dx,dy,yaw", [(12.0, 7.0, 14.0), (-9.0, -11.0, -12.0), (0.0, 15.0, 5.0), (14.0, -3.0, 0.0)])
def test_sweeping_between_two_pushes_leaves_the_part_within_a_millimetre(dx, dy, yaw):
    """Edge pushes from -x then +x (twice), to faces at x = -15 and x = +45 of the nominal place."""
    w, p, arm, _, edge = _world(BAR, x=dx, y=300.0 + dy, yaw=yaw)
    arm.speed = 80.0
    z = 75.0
    for _ in range(2):
        for start, stop in ((-110.0, -20.0), (140.0, 50.0)):
            arm.move_to(Transform.xyz_rz(start, 300.0, z, -90.0))  # hand y along world x... edge along y
            arm.wait()
            arm.move_to(Transform.xyz_rz(start, 300.0, z, 0.0))
            arm.wait()
            edge.lower()
            arm.move_to(Transform.xyz_rz(stop, 300.0, z, 0.0))
            arm.wait()
            edge.lift()
            arm.move_to(Transform.xyz_rz(start, 300.0, z, 0.0))
            arm.wait()
    # The second push leaves the high face (origin + 1.5 cubes) on the edge's face at x = 45.
    assert p.x + 1.5 * p.cube == pytest.approx(45.0, abs=1.0)
    assert abs((p.yaw + 45) % 90 - 45) < 1.0


@pytest.mark.parametrize("off,yaw", [(8.0, 0.0), (-12.0, 0.0), (5.0, 10.0), (-3.0, -20.0), (8.0, 25.0)])
def test_closing_fingers_centre_an_off_centre_cube(off, yaw):
    w, p, arm, grip, _ = _world(((0, 0, 0),), x=0.0, y=300.0 + off, yaw=yaw)
    arm.move_to(Transform.xyz_rz(0.0, 300.0, 15.0, 0.0))
    arm.wait()
    grip.close()
    grip.wait()
    assert grip.holding and grip.width == pytest.approx(p.cube, abs=0.1)
    hand = w.hand_pose
    cube = w.part_pose("p")
    # Centred along the jaw (the hand's y) and square to the fingers.
    along = (np.array(cube.position[:2]) - np.array(hand.position[:2])) @ np.array([0.0, 1.0])
    assert abs(along) < 0.05
    assert abs((cube.yaw - hand.yaw + 45) % 90 - 45) < 0.5
    assert [e.kind for e in w.events] == ["grasp"]


def test_closing_on_nothing_is_not_holding():
    w, p, arm, grip, _ = _world(((0, 0, 0),), x=200.0)
    arm.move_to(Transform.xyz_rz(0.0, 300.0, 15.0, 0.0))
    arm.wait()
    grip.close()
    grip.wait()
    assert not grip.holding and grip.width < 1.0


@pytest.mark.parametrize("x,topples", [(10.0, True), (-20.0, False), (-45.0, False), (-70.0, True)])
def test_a_part_over_the_edge_of_the_regrasp_table_topples_and_is_reported(x, topples):
    """A bar of three cubes on a 50 mm table top: it stays only if its centre of mass is over the top."""
    table = RegraspTable(x=0.0, y=300.0, height=60.0, size=(50.0, 50.0))
    p = Part("bar", "test", 30.0, ((0, 0, 0), (1, 0, 0), (2, 0, 0)), x=x, y=300.0, z=75.0)
    w = World({"bar": p}, regrasp=table)
    kinds = [e.kind for e in w.events]
    assert ("topple" in kinds) == topples
    if topples:
        assert p.bottom < 60.0 - 1.0  # it fell off the top
        assert any("centre of mass" in e.detail for e in w.events)
    else:
        assert p.bottom == pytest.approx(60.0)


def test_release_with_a_pitched_wrist_changes_the_orientation():
    w, p, arm, grip, _ = _world(ELL, x=0.0, y=300.0)
    arm.move_to(Transform.xyz_rz(0.0, 300.0, 45.0, 0.0))   # the top cube (0, 0, 1)
    arm.wait()
    grip.close()
    grip.wait()
    arm.move(dz=100.0)
    arm.wait()
    arm.pitch(-90.0)
    arm.wait()
    arm.move_to(Transform.xyz_rz(0.0, 300.0, 45.0, 0.0) @ Transform.ry(-90.0))
    arm.wait()
    grip.open()
    grip.wait()
    assert sorted(p.cells) != sorted(ELL)
    assert min(c[2] for c in p.cells) * p.cube + p.z - p.cube / 2 == pytest.approx(0.0, abs=1e-6)


def test_force_limited_descent_stops_on_the_support():
    w, p, arm, grip, _ = _world(((0, 0, 0),), x=0.0)
    arm.move_to(Transform.xyz_rz(0.0, 300.0, 15.0, 0.0))
    arm.wait()
    grip.close()
    grip.wait()
    arm.move_to(Transform.xyz_rz(150.0, 300.0, 100.0, 0.0))
    arm.wait()
    arm.speed = 100.0
    arm.move_to(Transform.xyz_rz(150.0, 300.0, -40.0, 0.0))
    arm.wait()
    # Stopped with the held cube resting on the table: tool point at the cube's centre height.
    assert arm.here().position[2] == pytest.approx(15.0, abs=0.6)
    assert w.part_pose("p").position[2] == pytest.approx(p.cube / 2, abs=0.05)


def test_the_adept_is_precise_and_reports_its_belief():
    w, p, arm, _, _ = _world(((0, 0, 0),), x=400.0)
    errs = []
    for k in range(8):
        goal = Transform.xyz_rz(-200.0 + 50 * k, 250.0 + 20 * k, 120.0, 10.0 * k)
        arm.move_to(goal)
        arm.wait()
        assert arm.here().isclose(goal, 1e-9)
        errs.append(np.linalg.norm(np.array(w.hand_pose.position) - np.array(goal.position)))
    assert 0.01 < max(errs) < 0.6
    # Repeatability: the same place twice lands within a few hundredths of a millimetre.
    goal = Transform.xyz_rz(0.0, 300.0, 100.0, 0.0)
    a = []
    for _ in range(2):
        arm.move_to(goal)
        arm.wait()
        a.append(np.array(w.hand_pose.position))
        arm.move_to(Transform.xyz_rz(100.0, 300.0, 150.0, 0.0))
        arm.wait()
    assert np.linalg.norm(a[0] - a[1]) < 0.1


def test_a_roll_is_out_of_reach():
    with pytest.raises(ValueError, match="5-DOF"):
        decompose(Transform.rx(30.0))


def test_error_parameters_are_drawn_per_seed():
    a = AdeptErrors.draw(stream(1, "adept"))
    b = AdeptErrors.draw(stream(1, "adept"))
    c = AdeptErrors.draw(stream(2, "adept"))
    assert np.array_equal(a.amp, b.amp) and not np.array_equal(a.amp, c.amp)


def _sweep_and_pick(seed):
    from somass.context import Context
    from somass.modules import sensorless as m

    c = build(default_cell(), seed, cameras=False)
    ctx = Context(c.devices)
    m.zpatget(ctx, c.locations["b4.get"], Transform.rz(90), -1.5, 0.5, Transform.rz(0), -1.5, 0.5)
    m.zget(ctx, c.locations["b4.get"])
    return c


def test_same_seed_same_trajectory_different_seed_different():
    a, b, d = _sweep_and_pick(5), _sweep_and_pick(5), _sweep_and_pick(6)
    for n in a.world.parts:
        assert a.world.part_pose(n) == b.world.part_pose(n)
    assert a.world.hand_pose == b.world.hand_pose and a.world.now == b.world.now
    assert [(e.time, e.kind, e.part) for e in a.world.events] == [(e.time, e.kind, e.part) for e in b.world.events]
    assert any(a.world.part_pose(n) != d.world.part_pose(n) for n in a.world.parts)


def test_build_draws_disturbances_within_range_and_keeps_nominal_locations():
    c = build(default_cell(), 3, disturbance=(10.0, 5.0), cameras=False)
    spec = c.spec
    for n, ps in spec.parts.items():
        p = c.world.parts[n]
        assert abs(p.x - ps.get[0]) <= 10.0 + 1e-9 and abs(p.y - ps.get[1]) <= 10.0 + 1e-9
        assert abs(p.yaw - ps.get[3]) <= 5.0 + 1e-9
        assert abs(p.cube - spec.cube) <= spec.tolerance
        assert c.locations[f"{n}.get"].position == (ps.get[0], ps.get[1], ps.get[2])
    assert c.devices.constants["cube"] == 30.0 and c.devices.clock.now == 0.0


def test_solids_show_everything():
    c = build(default_cell(), 1, cameras=False)
    mats = {s.material for s in c.world.solids()}
    owners = {s.owner for s in c.world.solids()}
    assert {"wood", "hand", "finger", "fingertip", "marker", "edge", "regrasp"} <= mats
    assert {f"b{i}" for i in range(1, 8)} <= owners
    assert sum(1 for s in c.world.solids() if s.material == "wood") == 27


DEFAULT = load(default_cell()).raw


@pytest.mark.parametrize("edit,message", [
    (lambda t: t.replace("get = [260.0, 480.0, 60.0, 0.0]", "get = [260.0, 480.0]"),
     "field parts.b4.get: expected 4 numbers"),
    (lambda t: t.replace("cube = 30.0          # nominal cube size", 'cube = "big"'), "field cube: expected a number"),
    (lambda t: t.replace("xy = 30.0", "xy = -3.0"), "field disturbance"),
    (lambda t: t.replace("mu_table = 0.4", "mu_table = 0.4\nmu_tabel = 0.3"), "field physics.mu_tabel: unknown key"),
    (lambda t: t.replace('piece = "fork3"', "piece = 3"), "field parts.b4.piece"),
    (lambda t: t + "\n[oops\n", "error:"),
])
def test_bad_cell_files_name_the_field(edit, message, tmp_path):
    text = edit(default_cell().read_text())
    f = tmp_path / "x.toml"
    f.write_text(text)
    with pytest.raises(CellError) as exc:
        load(f)
    assert message in str(exc.value) and str(f) in str(exc.value)


def test_score_counts_cells_errors_and_verdict():
    cells = {"a": ((0, 0, 0), (1, 0, 0)), "b": ((0, 0, 0), (0, 1, 0))}
    parts = {"a": Part("a", "bar", 30.0, cells["a"], x=0.0, y=300.0, z=15.0),
             "b": Part("b", "bar", 30.0, cells["b"], x=30.0 * 3 + 2.0, y=300.0, z=15.0)}
    w = World(parts, regrasp=None)
    w.advance(0.1)
    t = Target(Transform.xyz_rz(0.0, 300.0, 0.0), 30.0,
               {"a": frozenset({(0, 0, 0), (1, 0, 0)}), "b": frozenset({(3, 0, 0), (3, 1, 0)})})
    s = score(w, t)
    assert s.verified and s.parts["b"].position_error == pytest.approx(2.0, abs=1e-6)
    parts["b"].x += 14.0  # now in the wrong cells
    w2 = World({k: Part(k, v.piece, v.cube, v.cells, x=v.x, y=v.y, z=v.z) for k, v in parts.items()}, regrasp=None)
    s2 = score(w2, t)
    assert not s2.verified and not s2.parts["b"].in_place and s2.parts["a"].in_place
    assert any("wrong cells" in r for r in s2.reasons)


# --- speed helpers that must give the same bits as what they replace ------------------------
@pytest.mark.parametrize("yaw, cells", [(0.0, ((0, 0, 0),)), (37.5, ((0, 0, 0), (1, 0, 0), (1, 1, 1))),
                                        (-120.25, ((0, 0, 0), (0, 1, 0), (-1, 1, 2)))])
def test_the_descents_cube_footprint_is_the_parts_own_to_the_bit(yaw, cells):
    from sim.settle import _footprint

    p = Part("p", "L", 30.0, cells, 123.4, -56.7, 15.0, yaw=yaw)
    centres = p.cube_centres()
    for i in range(len(cells)):
        assert np.array_equal(_footprint(p, centres[i]), p.footprint(i))


def test_the_pushers_targets_are_remembered_only_for_the_same_hand_pose_jaw_and_edge():
    w = World({})
    first = w._pusher_targets()
    assert w._pusher_targets() is first                         # same pose object, jaw and edge: remembered
    w.hand_pose = Transform.xyz_rz(0.0, 300.0, 300.0, 0.0)     # an equal pose, a new object: computed again
    again = w._pusher_targets()
    assert again is not first and again == first
    w.jaw_width = 20.0
    narrower = w._pusher_targets()
    assert narrower != again                                    # the fingers moved in
    assert narrower == w._compute_targets()
    w.edge_down = True
    assert w._pusher_targets() == w._compute_targets() != narrower


def _as_tuples(solids):
    return [(s.pose.matrix.tobytes(), s.size, s.material, s.owner) for s in solids]


def test_the_hand_solids_are_remembered_only_for_the_same_hand_pose_jaw_and_edge():
    """World.solids() hands back the very hand solids while the hand stays put, fresh ones once anything moves."""
    w, p, arm, grip, edge = _world(BAR)
    first = w.solids()
    again = w.solids()
    hand = [s for s in first if s.owner != "p"]
    assert [s for s in again if s.owner != "p"] == hand and all(a is b for a, b in zip(hand, again[-len(hand):]))

    def fresh():            # what the hand's solids are, made afresh
        w._hand_kept = None
        return _as_tuples(w._hand_solids())

    for change in (lambda: setattr(w, "hand_pose", Transform.xyz_rz(0.0, 300.0, 300.0, 0.0)),   # equal, new object
                   lambda: setattr(w, "hand_pose", Transform.xyz_rz(5.0, 300.0, 250.0, 30.0)),
                   lambda: setattr(w, "jaw_width", 20.0),
                   lambda: setattr(w._edge, "lo", w._edge.lo - 7.0)):
        before = w._hand_solids()
        change()
        now = w._hand_solids()
        assert now is not before
        assert _as_tuples(now) == fresh()
    arm.move(10.0, 0.0, -20.0)
    grip.close()
    edge.lower()
    w.advance(1.0)
    assert _as_tuples(w._hand_solids()) == fresh()


@pytest.mark.parametrize("seed", range(4))
def test_the_tips_clearance_skips_only_parts_clear_of_the_tip(seed, monkeypatch):
    """The bounding-circle skip in the descent's clearance changes no answer: the same as looking at every cube."""
    import sim.settle

    c = build(default_cell(), seed, cameras=False)
    w = c.world
    rng = np.random.default_rng(seed)
    names = sorted(w.parts)
    got, want = [], []
    for k in range(60):
        p = w.parts[names[k % len(names)]]
        x, y = p.x + rng.uniform(-70, 70), p.y + rng.uniform(-70, 70)
        w.hand_pose = Transform.xyz_rz(x, y, rng.uniform(5.0, 120.0), rng.uniform(-180, 180))
        w._targets = None
        got.append(w.vertical_clearance())
        with monkeypatch.context() as m:
            m.setattr(sim.settle, "_reach", lambda part: math.inf)     # nothing ruled out: every cube looked at
            want.append(w.vertical_clearance())
    assert got == want
    assert any(math.isfinite(g) and g < 100.0 for g in got)
