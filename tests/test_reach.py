"""reach and its modules on the simulated cell, through the devices only (thesis §4.4-4.8, §7.3).

The cell is built by ``sim.reach_setup`` with the camera drawn from §4.7's
ranges; the truth is read only here, to score.
"""
import math

import numpy as np
import pytest

from sim.reach_setup import trial, truth, with_camera
from sim.cellfile import load
from somass.context import Context
from somass.geometry import Transform
from somass.modules.single import servo as sv
from somass.modules.single.design import H, SPEED
from somass.modules.single.find_part import find_part
from somass.modules.single.hand import find_hand
from somass.modules.single.head import head_follow_hand_to
from somass.modules.single.meeting import meeting
from somass.modules.single.reach import reach, reach_run
from somass.modules.single.servoing import hand_move_above
from somass.modules.single.tracking import hand_move_track, settle_tips
from somass.modules.single.views import Servo
from somass.registry import ModuleFailure, Ref
from somass.data import default_cell


def _err(r, t):
    return math.hypot(r.x - t[0], r.y - t[1]), abs((r.yaw - t[2] + 45.0) % 90.0 - 45.0)


@pytest.mark.parametrize("seed, part", [(11, "b4"), (12, "b7"), (13, "b6"), (14, "b3")])
def test_reach_puts_the_hand_on_the_part(seed, part):
    sc, _ = trial(default_cell(), seed, part)
    ctx = Context(sc.devices)
    r = reach_run(ctx, sc.devices.locations[f"{part}.get"])
    pos, rot = _err(r, truth(sc, part))
    assert pos < 4.5 and rot < 6.0, (r, truth(sc, part))     # the thesis's worst: 3.29 mm, 5.26° (figure 4-14)
    assert 1 <= r.first_moves <= 6 and r.moves_to_2mm <= 4      # the thesis: 3-5 moves to 2 mm
    # the hand ends in grasping position: above the part's top, within reach of zget
    hand = sc.world.hand_pose.position
    assert 60.0 < hand[2] < 80.0


def test_reach_writes_the_part_location_back_by_reference():
    sc, _ = trial(default_cell(), 15, "b5")
    box = {"p": sc.devices.locations["b5.get"]}
    ref = Ref("b5.get", lambda: box["p"], lambda v: box.__setitem__("p", v))
    reach(Context(sc.devices), ref)
    x, y, yaw = truth(sc, "b5")
    assert box["p"].position[2] == pytest.approx(60.0)            # z unchanged
    assert math.hypot(box["p"].position[0] - x, box["p"].position[1] - y) < 4.0
    assert abs(box["p"].yaw - yaw) < 4.0


def test_reach_never_needs_the_camera_pose():
    """Move the camera between two runs: the same part, found the same from both places."""
    spec = load(default_cell())
    found = []
    for k, shift in enumerate(([0.0, 0.0], [70.0, -90.0])):
        sc, pl = trial(spec, 21, "b4")          # the same seed: the part lies in the same place
        if k:
            target = sc.rig.placement.target
            moved = with_camera(spec, {"target": [target[0] + shift[0], target[1] + shift[1], target[2]]})
            sc, pl = trial(moved, 21, "b4", camera={"yaw": [8.0, 8.0], "distance": [620.0, 620.0]})
        eye = sc.devices.camera_named().lens.position
        found.append((reach_run(Context(sc.devices), sc.devices.locations["b4.get"]), truth(sc, "b4"), eye))
    (r1, t1, e1), (r2, t2, e2) = found
    assert np.linalg.norm(e1 - e2) > 50.0                         # the camera really moved
    assert t1 == pytest.approx(t2)
    for r, t, _ in found:
        pos, rot = _err(r, t)
        assert pos < 4.0 and rot < 4.0


def test_find_part_returns_the_top_edge_and_head_follow_hand_to_ends_with_the_part_in_view():
    sc, _ = trial(default_cell(), 31, "b7")
    ctx = Context(sc.devices)
    meeting(ctx)
    sc.devices.hand.speed = SPEED
    head_follow_hand_to(ctx, sc.devices.locations["b7.get"])
    lens = sc.devices.camera_named().lens
    part = sc.world.parts["b7"]
    assert lens.sees((part.x, part.y, part.top), margin=20)
    view = find_part(ctx)
    # the top face's corners, as the camera really sees them
    c, s = math.cos(math.radians(part.yaw)), math.sin(math.radians(part.yaw))
    h = part.cube / 2
    corners = lens.project([(part.x + c * dx - s * dy, part.y + s * dx + c * dy, part.top)
                            for dx, dy in ((h, -h), (h, h), (-h, h), (-h, -h))])
    far = corners[np.argsort(corners[:, 1])[:2]]                  # the two highest in the image: the far edge
    ends = np.array([view.edge.start, view.edge.end])
    d = min(np.abs(ends - far).max(), np.abs(ends - far[::-1]).max())
    assert d < 4.0, (ends, far)


@pytest.mark.parametrize("kw, module", [
    (dict(camera={"focal": [160.0, 160.0]}), {"find-fingertips"}),      # a wide-angle lens: tips too small
    (dict(pitch=(4.0, 4.0)), {"hand-approach", "hand-move-above", "hand-rotate-to-parallel"}),  # near horizontal
    (dict(pitch=(8.0, 8.0)), {"hand-approach", "hand-move-above", "hand-rotate-to-parallel"}),
    (dict(raw={"lamp": {"ambient": 0.02, "diffuse": 0.03}}), {"meeting", "find-part"}),  # no contrast
])
def test_failure_conditions_are_named(kw, module):
    """§4.7's failure conditions end in a named failure, never in a wrong answer."""
    sc, _ = trial(default_cell(), 7, "b4", **kw)
    with pytest.raises(ModuleFailure) as exc:
        reach_run(Context(sc.devices), sc.devices.locations["b4.get"])
    assert exc.value.module in module, str(exc.value)


def test_reach_is_deterministic():
    out = []
    for _ in range(2):
        sc, _ = trial(default_cell(), 41, "b1")
        out.append(reach_run(Context(sc.devices), sc.devices.locations["b1.get"]))
    assert out[0] == out[1]


@pytest.mark.parametrize("start", [(18.0, -12.0), (-15.0, 20.0), (25.0, 5.0)])
def test_hand_move_above_converges_from_random_starts(start):
    """Equations 4.1-4.5 on the cell: from T₁ (the fingertip vector), back to an image point in a few moves."""
    sc, _ = trial(default_cell(), 51, "b3")
    ctx = Context(sc.devices)
    hand = sc.devices.hand
    meeting(ctx)
    hand.speed = SPEED
    head_follow_hand_to(ctx, sc.devices.locations["b3.get"])
    servo = Servo(find_hand(ctx))
    settle_tips(ctx, servo)
    m0 = servo.tips.mid
    hand_move_track(ctx, (0.0, 0.0, -H), servo)
    span = sc.devices.gripper.width + ctx.hand_shape.finger_thickness
    el = sv.elevation(servo.tips.vector, span, servo.tips.mid - m0, H)
    servo.T = sv.first_estimate(servo.tips.vector, span, sv.Elevation(el.scale, max(el.sin, 0.25), el.cos),
                                hand.here().yaw)
    goal_px, goal_true = servo.tips.mid, np.asarray(sc.world.hand_pose.position[:2])
    hand_move_track(ctx, (*start, 0.0), servo)                 # a random start, ~20-25 mm away
    moves = hand_move_above(ctx, goal_px, servo)
    assert moves <= 6
    assert np.linalg.norm(np.asarray(sc.world.hand_pose.position[:2]) - goal_true) < 2.0
