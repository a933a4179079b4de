"""Support friction (docs/architecture.md §6, thesis §4.1.2 patting): a part resting on another is held by
friction to it, not to the table.  Pushed from below it rides along; pushed itself it slides over its support
(μ of wood on wood), and the support, held to the table by both weights, stays."""
from __future__ import annotations

import math

import pytest

from sim.adept import AdeptArm, SweepEdge
from sim.config import Physics
from sim.part import Part
from sim.seeds import stream
from sim.world import World
from somass.geometry import Transform

BASE = ((0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0))   # a 2 x 2 slab on the table
TOP = ((0, 0, 0),)                                    # one cube on its (0, 0) corner


def _stack(seed: int = 1):
    base = Part("base", "slab", 30.0, BASE, x=0.0, y=300.0, z=15.0)
    top = Part("top", "cube", 30.0, TOP, x=0.0, y=300.0, z=50.0)
    w = World({"base": base, "top": top}, regrasp=None)
    return w, base, top


def _forces(w: World, name: str) -> tuple[float, float]:
    """The summed max_force of a part's pivot joints, and of its gear joints (N·mm units of the sim)."""
    import pymunk
    piv = sum(j.max_force for j, *_ in w._friction[name] if isinstance(j, pymunk.PivotJoint))
    gear = sum(j.max_force for j, *_ in w._friction[name] if isinstance(j, pymunk.GearJoint))
    return piv, gear


def test_a_stacked_part_is_held_to_its_support_and_the_support_carries_both_weights():
    w, base, top = _stack()
    ph = Physics()
    assert top.bottom == pytest.approx(30.0)
    # The top cube's friction joints go to the base's body, at μ of wood on wood times its weight ...
    assert {j.a for j, *_ in w._friction["top"]} == {w._bodies["base"]}
    piv, gear = _forces(w, "top")
    assert piv == pytest.approx(ph.mu_part * top.mass * ph.gravity)
    assert gear == pytest.approx(ph.mu_part * top.mass * ph.gravity * ph.spin_lever)
    # ... and the base's go to the table, carrying the weight of both.
    assert {j.a for j, *_ in w._friction["base"]} == {w.space.static_body}
    piv, _ = _forces(w, "base")
    assert piv == pytest.approx(ph.mu_table * (base.mass + top.mass) * ph.gravity)


def test_a_part_on_two_supports_splits_its_weight_by_area():
    a = Part("a", "cube", 30.0, ((0, 0, 0),), x=0.0, y=300.0, z=15.0)
    b = Part("b", "cube", 30.0, ((0, 0, 0),), x=30.0, y=300.0, z=15.0)
    bar = Part("bar", "bar", 30.0, ((0, 0, 0), (1, 0, 0)), x=10.0, y=300.0, z=50.0)  # 20 mm on a, 30 on b
    w = World({"a": a, "b": b, "bar": bar}, regrasp=None)
    ph = Physics()
    by = {}
    import pymunk
    for j, sup, *_ in w._friction["bar"]:
        if isinstance(j, pymunk.PivotJoint):
            by[sup] = by.get(sup, 0.0) + j.max_force
    weight = ph.mu_part * bar.mass * ph.gravity
    assert by["a"] == pytest.approx(weight * 20 / 50, rel=1e-3)
    assert by["b"] == pytest.approx(weight * 30 / 50, rel=1e-3)
    assert _forces(w, "a")[0] == pytest.approx(ph.mu_table * (a.mass + bar.mass * 20 / 50) * ph.gravity, rel=1e-3)


def test_pushed_from_below_it_rides_along():
    w, base, top = _stack()
    arm, edge = AdeptArm(w, stream(1, "adept")), SweepEdge(w)
    arm.speed = 300.0
    arm.move_to(Transform.xyz_rz(-60.0, 315.0, 150.0, 0.0))
    arm.wait()
    edge.lower()
    arm.speed = 30.0
    push = 20.0   # the edge's face from -20 to 0: the base's low face (-15) goes to +0 - 5 = -> 15 mm of push
    arm.move_to(Transform.xyz_rz(-15.0 - 5.0 + push - 0.0, 315.0, 150.0, 0.0))
    arm.wait()
    edge.lift()
    arm.move_to(Transform.xyz_rz(-60.0, 315.0, 150.0, 0.0))
    arm.wait()
    w.advance(0.5)
    moved = base.x - 0.0
    assert moved > 10.0
    # The cube went with its support, to within the slip of its start and stop (a fraction of a mm).
    assert top.x - base.x == pytest.approx(0.0, abs=0.3)
    assert top.y - base.y == pytest.approx(0.0, abs=0.3)
    assert top.bottom == pytest.approx(30.0) and not [e for e in w.events if e.kind == "topple"]


@pytest.mark.parametrize("v", [40.0, 80.0])
def test_pushed_itself_it_slides_over_its_support_and_stops_as_wood_on_wood_says(v):
    """Set sliding at v over a still support, the cube is slowed by μ_part g; the support stays.

    pymunk moves a body by its velocity before it applies the step's impulses, so in steps of dt the
    slide is dt · Σ max(0, v - n μ g dt) for n = 0, 1, …: v² / (2 μ g) plus about v dt / 2.
    """
    w, base, top = _stack()
    ph = Physics()
    w._bodies["top"].velocity = (v, 0.0)
    w._awake.add("top")
    w.advance(1.0)
    a, dt = ph.mu_part * ph.gravity, ph.step

    def slide(a):
        return dt * sum(max(0.0, v - n * a * dt) for n in range(1000))
    want = slide(a)
    assert top.x == pytest.approx(want, rel=0.02)
    assert abs(top.y - 300.0) < 0.05   # the pivot and gear solved together wander a little sideways
    # The base felt the reaction (μ_part m_top g) but the table holds it with μ_table (m_base + m_top) g.
    assert math.hypot(base.x, base.y - 300.0) < 0.01
    # Tied to the table instead (μ_table), it would have stopped sooner.
    assert want > slide(ph.mu_table * ph.gravity) + 0.05


def test_grasping_the_support_drops_the_rider_onto_the_table_and_re_ties_it():
    w, base, top = _stack()
    w.grasp("base")
    assert top.bottom == pytest.approx(0.0)
    assert {j.a for j, *_ in w._friction["top"]} == {w.space.static_body}
