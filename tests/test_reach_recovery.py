"""reach's self-checks and recoveries, each set up in the cell and shown recovering or failing by name.

Each test makes one module call on a cell built by ``sim.reach_setup`` (the
part under test alone on the table); the truth is read only to set the
condition up and to score.  Thesis §3.3 and §7.2: a module makes its own
assumptions true, or says which one broke; it does not pass a wrong answer on.
"""
import math

import numpy as np
import pytest

from sim.reach_setup import trial, truth
from somass.context import Context
from somass.geometry import Transform
from somass.modules.single import servo as sv
from somass.modules.single import view as V
from somass.modules.single.design import SPEED
from somass.registry import ModuleFailure
from somass.data import default_cell


def _elevation_of_hand(sc) -> float:
    """The true angle (degrees) between the table and the line from the camera to the hand (scoring only)."""
    eye = np.asarray(sc.rig.head.truth.position)
    v = np.asarray(sc.world.hand_pose.position) - eye
    return math.degrees(math.atan2(-v[2], math.hypot(v[0], v[1])))


def _hand_over_part(sc, part: str, ctx) -> Transform:
    """Meeting, then the hand to 2h above the part's nominal place with the camera following (as reach does)."""
    ctx.call("meeting")
    sc.devices.hand.speed = SPEED
    p = sc.devices.locations[f"{part}.get"]
    x, y, z = p.position
    ctx.call("hand-move-to", Transform.xyz_rz(x, y, z + 80.0, p.yaw))
    sc.devices.hand.wait()
    return p


def test_a_steep_camera_is_moved_back_to_a_view_of_50_degrees():
    """From 72° above (the default cell's RTX over a part below it), head-find-view moves the camera back."""
    sc, _ = trial(default_cell(), 3, "b4", pitch=(72.0, 72.0))
    ctx = Context(sc.devices)
    _hand_over_part(sc, "b4", ctx)
    ctx.call("head-look-down")
    before = _elevation_of_hand(sc)
    el = ctx.call("head-find-view")
    after = _elevation_of_hand(sc)
    assert before > 62.0
    assert el <= V.VIEW_STEEP and after < 56.0, (before, el, after)
    assert sc.devices.camera_named().lens.sees(sc.world.hand_pose.position, margin=10)


def test_a_view_already_low_enough_is_left_alone():
    sc, _ = trial(default_cell(), 3, "b4", pitch=(30.0, 30.0))
    ctx = Context(sc.devices)
    _hand_over_part(sc, "b4", ctx)
    ctx.call("head-look-down")
    eye = sc.rig.head.truth.position
    el = ctx.call("head-find-view")
    assert el <= V.VIEW_STEEP          # (the measure is rough when low: it is for telling a steep view)
    assert np.linalg.norm(np.asarray(sc.rig.head.truth.position) - np.asarray(eye)) < 1.0   # not moved


def test_a_view_it_cannot_lower_fails_by_name(monkeypatch):
    monkeypatch.setattr(V, "VIEW_MOVES", 0)
    sc, _ = trial(default_cell(), 3, "b4", pitch=(72.0, 72.0))
    ctx = Context(sc.devices)
    _hand_over_part(sc, "b4", ctx)
    ctx.call("head-look-down")
    with pytest.raises(ModuleFailure) as exc:
        ctx.call("head-find-view")
    assert exc.value.module == "head-find-view" and "still about" in str(exc.value)


def _closed_fingers_over_the_top(sc, part: str, ctx):
    """The hand turned parallel to the part, a few mm above its top, its x axis across the far edge."""
    x, y, yaw = truth(sc, part)
    top = sc.devices.locations[f"{part}.get"].position[2]
    hand = sc.devices.hand
    hand.move_to(Transform.xyz_rz(x, y, top + 20.0, yaw))      # at the arm's own speed: nothing watches
    hand.wait()
    hand.speed = SPEED
    ax, _ = sv.hand_axes(yaw)
    far = np.array([x, y]) + 0.5 * sc.world.parts[part].cube * ax      # the true far edge (the camera on -x)
    return top, ax, far


@pytest.mark.parametrize("off", [-5.0, 2.5, 6.0, 12.0, -14.0])
def test_hand_feel_edge_finds_the_far_edge_the_camera_misplaced(off):
    """The camera put the far edge *off* mm out along the hand's x: the touch finds it to under a mm
    (beyond the first ±8 mm it looks further, as it had to at seed 337 of the reach cell)."""
    sc, _ = trial(default_cell(), 5, "b3")
    ctx = Context(sc.devices)
    top, ax, far = _closed_fingers_over_the_top(sc, "b3", ctx)
    felt = ctx.call("hand-feel-edge", top, ax, far + off * ax)
    assert abs(float((felt - far) @ ax)) < 1.0, (felt, far)


@pytest.mark.parametrize("off", [-30.0, 30.0])
def test_an_edge_a_cube_off_fails_by_name(off):
    """A location a cube from the part's (what zput found 30 mm too high): hand-feel-edge says so."""
    sc, _ = trial(default_cell(), 5, "b3")
    ctx = Context(sc.devices)
    top, ax, far = _closed_fingers_over_the_top(sc, "b3", ctx)
    with pytest.raises(ModuleFailure) as exc:
        ctx.call("hand-feel-edge", top, ax, far + off * ax)
    assert exc.value.module == "hand-feel-edge"
    assert ("not on the top face" in str(exc.value)) == (off > 0)
