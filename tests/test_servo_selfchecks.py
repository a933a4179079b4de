"""The image servo's self-checks, each with its condition set up in the cell (thesis §3.3, §4.4.2, §4.7, §7.2).

A module checks its result against what it senses and recovers, or fails by
name; it does not pass a wrong answer on.  Each test below builds a cell with
``sim.reach_setup`` (the part alone on the table, the camera placed as the
test needs), makes the condition, and shows the check at work.  The truth is
read only to set the condition up and to score.
"""
import math

import cv2
import numpy as np
import pytest

from sim.reach_setup import trial, truth
from somass.context import Context
from somass.data import default_cell
from somass.modules.single import approach as ap
from somass.modules.single import servo as sv
from somass.modules.single.design import SPEED
from somass.modules.single.reach import reach_run
from somass.modules.single.tracking import settle_tips
from somass.modules.single.views import Servo, top_edges
from somass.registry import ModuleFailure
from somass.vision.pipeline import analyse


def _true_elevation(sc) -> float:
    """The angle (degrees) between the table and the line from the camera to the hand (scoring only)."""
    eye = np.asarray(sc.rig.head.truth.position)
    v = np.asarray(sc.world.hand_pose.position) - eye
    return math.degrees(math.atan2(-v[2], math.hypot(v[0], v[1])))


def _descended(pitch: float):
    """reach up to hand-approach's first map: the hand h above the part's top, T₁ from the fingertips."""
    sc, _ = trial(default_cell(), 7, "b4", pitch=(pitch, pitch))
    ctx = Context(sc.devices)
    ctx.call("meeting")
    sc.devices.hand.speed = SPEED
    ctx.call("head-follow-hand-to", sc.devices.locations["b4.get"])
    view = ctx.call("find-part")
    servo = Servo(view.tips)
    settle_tips(ctx, servo)
    _, yaw = ap._first_map(ctx, servo, sc.devices.gripper)
    return sc, ctx, servo, yaw


def _blind_along_the_sight(servo: Servo, yaw: float) -> None:
    """Make T's image of the hand's x axis (the line of sight) a sixth of itself: what T₁ keeps when the
    descent misreads the view and every servo move then goes across the line of sight."""
    ax, _ = sv.hand_axes(yaw)
    servo.T = servo.T - (1.0 - 1.0 / 6.0) * np.outer(servo.T @ ax, ax)


def test_a_low_elevation_reading_is_checked_by_a_move_along_the_line_of_sight():
    """A camera 18° down, T believing 2°: hand-approach moves the hand along the line of sight and back,
    reads the view again, and carries on (it used to fail 'near the horizontal' on a camera 28° down)."""
    sc, ctx, servo, yaw = _descended(22.0)
    _blind_along_the_sight(servo, yaw)
    assert sv.plane_elevation(servo.T, yaw) < ap.MIN_ELEVATION          # the unchecked reading would fail
    here = np.asarray(sc.devices.hand.here().position)
    el = ap._elevation(ctx, servo, yaw)
    true = _true_elevation(sc)
    assert abs(el - true) < 4.0, (el, true)
    assert np.allclose(np.asarray(sc.devices.hand.here().position), here, atol=0.5)   # and back where it was


def test_a_camera_truly_near_the_horizontal_still_fails_by_name():
    """The check does not talk a low camera up: 2° above the hand, after the probe, it is a named failure."""
    sc, ctx, servo, yaw = _descended(6.0)
    _blind_along_the_sight(servo, yaw)
    assert _true_elevation(sc) < ap.MIN_ELEVATION
    with pytest.raises(ModuleFailure) as exc:
        ap._elevation(ctx, servo, yaw)
    assert exc.value.module == "hand-approach" and "near the horizontal" in str(exc.value)


def _bent_outline(bend_deg: float):
    """A part's outline whose top edge (8° in the picture, 45 px) carries on 20 px further turned by
    *bend_deg*: a neighbouring cube's side almost in line with the top face's edge."""
    a1, a2 = math.radians(8.0), math.radians(8.0 + bend_deg)
    p0 = np.array([100.0, 100.0])
    p1 = p0 + 45.0 * np.array([math.cos(a1), math.sin(a1)])
    p2 = p1 + 20.0 * np.array([math.cos(a2), math.sin(a2)])
    pts = np.array([p0, p1, p2, p2 + (-5.0, 100.0), p0 + (-15.0, 100.0)])
    img = np.zeros((300, 300), np.uint8)
    cv2.fillPoly(img, [np.round(pts * 16).astype(np.int32)], 200, lineType=cv2.LINE_AA, shift=4)
    o = analyse(img, window=(20, 50, 250, 220), w=5, a=3.5, min_area=100).objects[0]
    return o, int(np.argmin(o.corners[:, 1]))


@pytest.mark.parametrize("bend", [0.0, 3.0, 4.0])
def test_a_top_edge_that_bends_gently_is_taken_up_to_the_bend(bend):
    """The corner filter does not see a 3-4° bend; the chord past it is 1.6° off the face's edge, which a view
    26° down turns into 5° on the table (reach-accuracy seed 3, trial 1).  The edge follows the boundary
    next to the corner instead."""
    o, i = _bent_outline(bend)
    cube_px = 51.0
    pair = top_edges(o, i, 0.35 * cube_px, 0.6 * cube_px)
    assert pair is not None
    top = min(pair, key=lambda e: abs(sv.line_angle(np.array([1.0, 0.0]), e.vector)))
    angle = math.degrees(math.atan2(top.vector[1], top.vector[0]))
    assert abs(angle - 8.0) < 0.6, angle


def test_the_ell_seen_low_and_off_head_on_is_reached_square():
    """The ell 26° down, 12° off head-on (reach-accuracy seed 3, trial 1): the bend in its outline and the
    perspective between the edge and the fingertips 40 mm above it made reach 8.9° off; rotating parallel
    again at the near point, next to the edge, and the edge up to its bend bring it within 3°."""
    sc, pl = trial(default_cell(), 3 * 100003 + 1, "b2")
    assert pl.pitch < 27.0 and pl.yaw > 10.0
    r = reach_run(Context(sc.devices), sc.devices.locations["b2.get"])
    x, y, yaw = truth(sc, "b2")
    assert abs((yaw - r.yaw + 45.0) % 90.0 - 45.0) < 3.0, (r, (x, y, yaw))
    assert math.hypot(x - r.x, y - r.y) < 2.0


class _JumpyReading:
    """A hand whose fingertip line the camera reads with a jump at parallel, standing in for the cell.

    What the reach cell does at 28-40° down with the fingertips ~45 px apart (diagnosis seeds 503, 511 of
    the reach chair): the tip centroids move in pixel steps as the tips turn, so a 0.5° turn near parallel
    flips the reading from about +0.9° to -0.9°.  Here the reading is the true misalignment pushed *jump*
    degrees away from zero, so no reading ever falls within the tolerance when the jump exceeds it.  It is
    the reading's model only (the ctx accessors rotate-to-parallel uses: hand, gripper, carried camera, and
    the two modules it calls); the truth is ``angle``, the fingertip line's true angle to the edge.
    """

    def __init__(self, angle: float, jump: float):
        self.angle, self.jump, self.turns = angle, jump, 0

    def tips(self):
        from types import SimpleNamespace

        from somass.modules.single.views import Tips
        a = math.radians(self.angle + math.copysign(self.jump, self.angle))
        return Tips(SimpleNamespace(centroid=(0.0, 0.0)), SimpleNamespace(centroid=(45.0 * math.cos(a), 45.0 * math.sin(a))))

    def hand(self):
        return self

    def wait(self):
        pass

    def gripper(self):
        return None

    def carried_camera(self):
        return None, None

    def call(self, name, *args):
        if name == "hand-rotate":
            self.angle += args[0]        # the fingertip line turns with the hand, anticlockwise for +
            self.turns += 1
            return None
        if name == "camera-track-tips":
            return self.tips()
        raise AssertionError(f"unexpected call {name}")


@pytest.mark.parametrize("start, jump", [(5.0, 0.0), (5.0, 1.5), (-12.0, 3.0), (20.0, 2.0), (3.0, 3.0), (-40.0, 1.0)])
def test_rotate_to_parallel_brackets_a_reading_that_jumps_at_parallel(start, jump):
    """Readings of opposite sign bracket the parallel; the hand turns inside the bracket and, once it is
    narrower than the tolerance, to its middle: parallel to within half the tolerance, in the turns allowed,
    where a damped step on the readings alone hunted until the turns ran out (a 3° jump: 'not parallel')."""
    from somass.modules.single.servoing import MAX_ROTATIONS, PARALLEL_TOL, hand_rotate_to_parallel
    from somass.modules.single.views import ImageEdge

    cell = _JumpyReading(start, jump)
    servo = Servo(cell.tips(), T=np.eye(2))
    hand_rotate_to_parallel(cell, ImageEdge((0.0, 0.0), (45.0, 0.0)), servo)
    assert abs(cell.angle) < (PARALLEL_TOL if jump == 0.0 else PARALLEL_TOL / 2.0), cell.angle
    assert cell.turns <= MAX_ROTATIONS + 1


def test_rotate_to_parallel_fails_by_name_when_the_readings_never_bracket():
    """A fingertip line the hand's turns do not move (the track on something else) is a named failure."""
    from somass.modules.single.servoing import hand_rotate_to_parallel
    from somass.modules.single.views import ImageEdge

    cell = _JumpyReading(6.0, 0.0)
    cell.call = lambda name, *args: cell.tips() if name == "camera-track-tips" else None   # turns do nothing
    servo = Servo(cell.tips(), T=np.eye(2))
    with pytest.raises(ModuleFailure) as exc:
        hand_rotate_to_parallel(cell, ImageEdge((0.0, 0.0), (45.0, 0.0)), servo)
    assert exc.value.module == "hand-rotate-to-parallel"


@pytest.mark.parametrize("distance, pitch", [(1500.0, 25.0), (1500.0, 50.0)])
@pytest.mark.parametrize("seed", [10, 12])
def test_reach_at_the_far_end_of_the_thesis_range_is_square_and_on_the_part(distance, pitch, seed):
    """§4.7's ranges (50-150 cm, 25-50° down) are where reach must not fail: at 150 cm the fingertips are
    ~40 px apart (44 px at 140 cm, against ~110 at 55 cm), where the fingertip line's reading is coarsest.
    A guard of the range, not of one recovery: the loop before the bracketed turns passed these too (seed
    10 there: 8 turns, 2.0° off).  Seeds 10 and 12 (6° and 18° off head-on): the first two of the four run
    at these corners (10-13, all within 1.7 mm / 2°, diagnosed on nothing)."""
    sc, pl = trial(default_cell(), seed, "b4", pitch=(pitch, pitch), camera={"distance": [distance, distance]})
    r = reach_run(Context(sc.devices), sc.devices.locations["b4.get"])
    x, y, yaw = truth(sc, "b4")
    assert math.hypot(x - r.x, y - r.y) < 2.5, (r, (x, y, yaw))
    assert abs((yaw - r.yaw + 45.0) % 90.0 - 45.0) < 2.5, (r, (x, y, yaw))


def _seed_802():
    """The default cell, seed 802 (diagnosis range), after sinit: bathtub's first reach is b2's."""
    from sim.cell import build

    sc = build(default_cell(), 802)
    ctx = Context(sc.devices)
    ctx.call("sinit")
    return sc, ctx


def _hand_over_b2_seed_802():
    """Seed 802 as reach's find-part sees it: the hand 2h above b2's nominal place, the camera 54° down, the
    hand's shadow joining each open fingertip's changed region to the jaw's middle, where the closed
    fingertips are."""
    sc, ctx = _seed_802()
    ctx.call("meeting")
    sc.devices.hand.speed = SPEED
    ctx.call("head-follow-hand-to", sc.devices.locations["b2.get"])
    return sc, ctx


def test_the_picture_without_fingers_never_shows_the_closed_fingertips():
    """without_fingers replaces the open fingers by the closed picture, but only nearer an open finger's place
    than the jaw's middle: at fdb0126 the shadow-joined region pasted the closed fingertips into the middle of
    the picture, find-part took them for b2's top corner, and hand-move-down-close felt for a top face 80 mm
    beyond the part ('no top face within 72 mm ... or 75 mm along the edge')."""
    from somass.modules.single.hand import hand_pictures
    from somass.modules.single.views import FINGER_CHANGE, FINGER_GROW, OPEN_SHARE, without_fingers
    from somass.vision.motion import changed, subtract_pictures

    sc, ctx = _hand_over_b2_seed_802()
    tips, closed, opened = hand_pictures(ctx)
    mx, my = (int(round(v)) for v in tips.mid)
    box = (slice(my - 6, my + 7), slice(mx - 6, mx + 7))     # the closed fingertips, at the jaw's middle
    assert int(closed[box].max()) - int(opened[box].max()) > 60      # they are there in the closed picture only
    # the condition: the changed region of an open fingertip reaches the middle
    moved = cv2.dilate(changed(subtract_pictures(closed, opened), FINGER_CHANGE, 1),
                       np.ones((FINGER_GROW, FINGER_GROW), np.uint8))
    _, labels = cv2.connectedComponents(moved, connectivity=8)
    lx, ly = (int(round(v)) for v in tips.left.centroid)
    assert (labels[box] == labels[ly, lx]).any()
    out = without_fingers(tips, closed, opened)
    assert np.array_equal(out[box], opened[box])
    # and the open fingertips are gone: what is left there is the closed picture's
    for b in (tips.left, tips.right):
        x, y = (int(round(v)) for v in b.centroid)
        assert int(out[y, x]) == int(closed[y, x])
    assert 0.0 < OPEN_SHARE < 0.5


def test_reach_with_the_shadow_joined_fingers_finds_the_part():
    """The same view, through reach: the part, not the closed fingertips (truth read only to score)."""
    sc, ctx = _seed_802()
    r = reach_run(ctx, sc.devices.locations["b2.get"])
    x, y, yaw = truth(sc, "b2")
    assert math.hypot(x - r.x, y - r.y) < 2.0, (r, (x, y, yaw))
    assert abs((yaw - r.yaw + 45.0) % 90.0 - 45.0) < 2.5, (r, (x, y, yaw))
