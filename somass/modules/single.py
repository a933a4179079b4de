"""Single-camera behavioural modules: ``reach`` and its hierarchy (thesis §4.4-4.8, §7.3, §7.6, appendix A).

``reach`` replaces ``zpatget`` in a SOMASS plan (§4.8): instead of sweeping
the part to a known place, it looks for it with one uncalibrated camera on a
second robot (the RTX) that follows the hand, servoes the hand over it in
image coordinates, and updates the plan's location so that ``zget`` picks the
part where it really is (§7.3).  The exact meaning of its argument is in
``docs/module-arguments.md``; how it works is in ``docs/reach.md``.

Everything here learns about the world through the devices only: no camera
pose, no calibration, no world model (§4.2).  What the modules know besides
the plan's locations are constants of their own design: the height h of the
approach plane (§4.4.3, h = 40 mm), the fingertip span, the meeting place of
the hand and the camera (§4.8), and the speed, 10 mm/s (§4.8).

Motions are asynchronous (DESIGN §5): "the hand moves while the camera
follows it" is a loop that starts the motion and then grabs, processes and
rotates until the hand stops.  Each frame advances the cell's clock.

The image-plane servo's mathematics is in :mod:`somass.modules.single_servo`;
the picture-level routines are in :mod:`somass.vision`.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from somass.geometry import Transform
from somass.modules import single_motion as _mo
from somass.modules import single_servo as sv
from somass.modules.single_views import (ImageEdge, PartView, ReachResult, Servo, Tips, top_edges, track_window,
                                        white, without_fingers)
from somass.registry import ModuleFailure, behaviour, param
from somass.vision.blobs import find_blobs
from somass.vision.fingertips import find_tip, track_fingertips
from somass.vision.marker import find_hand_marker as _marker_blob
from somass.vision.motion import changed, find_moving as _find_moving, subtract_pictures
from somass.vision.pipeline import analyse, grey
from somass.vision.threshold import otsu

_FAMILY = "single"

# --- constants of the modules' own design -------------------------------------
H = 40.0                #: mm the hand descends to the approach plane, which is h above the part's top (§4.4.3)
NEAR = 10.0             #: mm above the part's top where the hand ends (the "near point", §7.3)
SPEED = 10.0            #: mm/s, the speed of reach's motions (§4.8)
FINGER_THICKNESS = 8.0  #: mm: the fingertip centres are the jaw opening plus this apart
TIP_WIDTH = 20.0        #: mm: the white fingertips' width along the hand's x axis
MARKER_HEIGHT = 105.0   #: mm the marker's centre is above the tool point (the hand's own geometry)
TIP_LENGTH = 16.0       #: mm: the white fingertips' height; the tool point is at their middle
PROBE_CLEAR = 3.0       #: mm the fingertips start above the part's top when feeling for it
PROBE_DEPTH = 12.0      #: mm below the top the fingers may go looking for it
PROBE_STEP = 4.0        #: mm per step towards the camera when the top face is not under the fingers
TOUCH_TOL = 5.0         #: mm: a touch this close to the top's height is the top
FEEL_IN = 10.0          #: mm further in before feeling across the face, so the fingers are well on it
MAX_STEP_IN = 72.0      #: mm: the furthest hand-move-down-close steps towards the camera
MARKER = "green"        #: the colour of the hand marker (§4.5)
FOLLOW_DT = 0.8         #: s between the two pictures head-follow differences (the thesis's ~2 Hz full frames, §8.7)
FOLLOW_WAIT = 4.0       #: s head-follow waits for the hand to show moving before it gives up
MIN_MOTION = 40         #: changed pixels that count as the hand having moved
FACE_TRIAL = 30.0       #: degrees: hand-face-camera's trial turns either way
FACE_MAX = 90.0         #: degrees: the most it turns the hand (a quarter turn shows the fingers head-on from either side)
FACE_GOOD = 0.8         #: no turn when the span is already this share of the head-on span
FACE_MIN = 8.0          #: degrees: a smaller turn is not worth making
FACE_FLAT = 0.1         #: the squared span varying less than this share over the trials says nothing of the turn
TRACK_DT = 0.08         #: s per fingertip-tracking cycle (12.5 Hz for small windows, §6.9)
PX_PER_DEG = 16.0       #: the head's empirical gain: image pixels per degree of pan or tilt (§7.3)
MOVE_TOL = 0.5          #: mm: hand-move-above stops when its estimated remaining move is smaller
PX_TOL = 0.7            #: pixels: ... or when the image error is below the centroids' noise
MIN_UPDATE = 2.0        #: mm: shorter moves do not update T (their image is mostly centroid noise)
MAX_MOVES = 10          #: hand-move-above gives up after this many moves
MAX_TRAVEL = 75.0       #: mm: hand-move-above never goes further than this (the part is within ±30 mm, §4.8)
MIN_TIP_AREA = 6        #: pixels: a smaller white blob is not a fingertip one can track (§4.7)
MIN_TIP_SPAN = 30.0     #: pixels between the fingertips below which they are "too small in the image" (§4.7)
MIN_ELEVATION = 12.0    #: degrees: a camera lower than this sees the approach plane nearly edge-on (§4.7)
MIN_CONTRAST = 25       #: grey levels between the cloth and the part below which thresholding fails (§4.7)
#: The meeting place in the hand's coordinates when the cell names none (the default cell's hand home,
#: where the RTX's "home" aims; §4.8: "a predetermined position ... represented in the two robots").
MEETING = Transform.xyz_rz(0.0, 300.0, 300.0, 0.0)


# --- what the modules pass each other ------------------------------------------
# --- small helpers on the devices ------------------------------------------------
def _devices(ctx, module: str):
    c = ctx.cell
    if c.camera is None or c.head is None:
        raise ModuleFailure(module, "the cell has no camera on a head (the RTX, §4.5)")
    return c.hand, c.gripper, c.head, c.camera


def _grey_frame(camera, window=None) -> np.ndarray:
    return grey(camera.grab(window))


def _white_frame(camera, window=None) -> np.ndarray:
    return white(camera.grab(window, colour=True))


def _size(camera) -> tuple[int, int]:
    w, h = camera.size
    return int(w), int(h)


# --- robot motion ground modules (figure 7-4) -------------------------------------------
_MOTION = "§7.7, figure 7-4"


@behaviour("hand-move-to", objective="Start a straight-line motion of the hand to a location.",
           params=(param("loc", "value", doc="Transform, base frame"),), assumptions=("the location is reachable",),
           failures=("the arm refuses the location",), section=_MOTION, family=_FAMILY, level="ground")
def hand_move_to(ctx, loc):
    _mo.hand_move_to(ctx, loc)


@behaviour("hand-move", objective="Start a relative translation of the hand (mm, base frame).",
           params=(param("dx", "value"), param("dy", "value"), param("dz", "value")),
           failures=("the arm refuses the location",), section=_MOTION, family=_FAMILY, level="ground")
def hand_move(ctx, dx, dy, dz):
    _mo.hand_move(ctx, dx, dy, dz)


@behaviour("hand-rotate", objective="Start a relative rotation of the hand about the vertical (degrees).",
           params=(param("angle", "value"),), section=_MOTION, family=_FAMILY, level="ground")
def hand_rotate(ctx, angle):
    _mo.hand_rotate(ctx, angle)


@behaviour("hand-stop", objective="Stop the hand where it is.", section=_MOTION, family=_FAMILY, level="ground")
def hand_stop(ctx):
    _mo.hand_stop(ctx)


@behaviour("head-move-to", objective="Start a motion of the camera head to one of its own named locations.",
           params=(param("name", "value", doc="the head's location name, e.g. home"),),
           failures=("the head has no such location",), section=_MOTION, family=_FAMILY, level="ground")
def head_move_to(ctx, name):
    _mo.head_move_to(ctx, name)


@behaviour("head-rotate", objective="Pan and tilt the camera head and wait until it is still.",
           params=(param("pan", "value"), param("tilt", "value")), section=_MOTION, family=_FAMILY, level="ground")
def head_rotate(ctx, pan, tilt):
    _mo.head_rotate(ctx, pan, tilt)


# --- visual ground modules that drive the camera -------------------------------------
@behaviour(
    "find-hand-marker",
    objective="Locate the brightly coloured marker on the hand in a colour picture (its centroid).",
    params=(),
    assumptions=("the marker is in view and is the only saturated patch of its colour",),
    failures=("no hand marker in view",),
    section="§4.5, §7.3, appendix A", family=_FAMILY, level="ground",
    returns="(x, y) image centroid of the marker",
)
def find_hand_marker(ctx) -> np.ndarray:
    _, _, _, cam = _devices(ctx, "find-hand-marker")
    blob = _marker_blob(cam.grab(colour=True), MARKER, min_area=6)
    if blob is None:
        raise ModuleFailure("find-hand-marker", "no hand marker in view")
    return np.asarray(blob.centroid)


@behaviour(
    "find-fingertips",
    objective="Locate the left and right fingertips: in two windows made from the difference picture, "
              "the lowest white blobs.",
    params=(param("w", "value", doc="the difference picture of find-hand (fingers closed vs open)"),
            param("image", "value", doc="the picture with the fingers open")),
    assumptions=("only the fingers changed between the two pictures", "the fingertips are white"),
    failures=("fewer than two fingertips found", "the fingertips are too small in the image"),
    section="§4.6, appendix A", family=_FAMILY, level="ground",
    returns="Tips (left, right blobs)",
)
def find_fingertips(ctx, w, image) -> Tips:
    g = grey(image)
    moved = changed(w, 30, 1)
    vals = g[moved > 0]
    if vals.size < 2 * MIN_TIP_AREA:
        raise ModuleFailure("find-fingertips", "the fingers did not show moving (nothing changed between the pictures)")
    level = otsu(np.bincount(vals, minlength=256))       # the tips against the dark fingers and cloth
    bright = (moved > 0) & (g > level)
    blobs = [b for b in find_blobs(bright.astype(np.uint8), g) if b.area >= 2]
    if len(blobs) < 2:
        raise ModuleFailure("find-fingertips", f"found {len(blobs)} fingertip(s), expected 2")
    two = sorted(blobs[:2], key=lambda b: b.centroid[0])
    tips = []
    for b in two:
        x, y, bw, bh = b.bbox
        win = (x - bw, y - bh, 3 * bw, 3 * bh)
        t = find_tip(g, win, min_area=2, min_level=0)
        tips.append(t if t is not None else b)
    out = Tips(tips[0], tips[1])
    if min(out.left.area, out.right.area) < MIN_TIP_AREA or out.span < MIN_TIP_SPAN:
        raise ModuleFailure("find-fingertips", f"the fingertips are too small in the image "
                                               f"({out.span:.0f} px apart, {min(out.left.area, out.right.area)} px): "
                                               "a wide-angle lens or a camera too far away (§4.7)")
    return out


@behaviour(
    "find-hand",
    objective="Locate the hand by the difference of two pictures, fingers closed and fingers open.",
    params=(),
    assumptions=("the hand is empty and still, in view", "nothing else moves meanwhile"),
    uses=("find-fingertips", "subtract-pictures", "take-picture"),
    failures=("fewer than two fingertips found", "the fingertips are too small in the image"),
    section="§4.6, §7.3, appendix A", family=_FAMILY, level="ground",
    returns="Tips, with the fingers open",
)
def find_hand(ctx) -> Tips:
    return _hand_pictures(ctx)[0]


def _hand_pictures(ctx) -> tuple[Tips, np.ndarray, np.ndarray]:
    """find-hand, keeping its two pictures (grey, fingers closed and open) for find-part."""
    hand, gripper, _, cam = _devices(ctx, "find-hand")
    hand.wait()
    gripper.close()
    gripper.wait()
    closed = cam.grab(colour=True)
    gripper.open()
    gripper.wait()
    opened = cam.grab(colour=True)
    wo = white(opened)
    tips = find_fingertips(ctx, subtract_pictures(white(closed), wo), wo)
    return tips, grey(closed), grey(opened)


def _track_once(cam, tips: Tips, threshold: int) -> Tips | None:
    size = _size(cam)
    win = track_window(tips, size)
    full = _embed(cam, win, _white_frame(cam, win))
    box = tuple(int(max(24, 2.5 * max(b.bbox[2], b.bbox[3]))) for b in (tips.left,))
    found = track_fingertips(full, (tips.left, tips.right), threshold, size=(box[0], box[0]), min_similarity=0.2)
    if found is None:
        return None
    a, b = sorted(found, key=lambda t: t.centroid[0])
    return Tips(a, b)


@behaviour(
    "camera-track-tips",
    objective="Keep the fingertips located while the hand moves: small windows centred on each, "
              "the most similar white blobs.",
    params=(param("p", "value", doc="Tips: where the fingertips were"),
            param("threshold", "value", doc="the fingertip threshold found once at the start (§8.7)")),
    assumptions=("the hand moves slowly enough for the windows (10 mm/s, §4.8)", "the camera does not move"),
    failures=("lost track of the fingertips",),
    section="§4.6, §7.3, appendix A", family=_FAMILY, level="ground",
    returns="Tips where the hand stopped, or None when the track is lost",
)
def camera_track_tips(ctx, p: Tips, threshold: int) -> Tips | None:
    hand, _, _, cam = _devices(ctx, "camera-track-tips")
    clock = ctx.cell.clock
    tips = p
    while True:
        was_moving = hand.moving
        clock.sleep(TRACK_DT * (1.0 - 1.0 / 16.0))
        tips = _track_once(cam, tips, threshold)
        if tips is None:
            return None
        if not was_moving:
            return tips


# --- the camera head ---------------------------------------------------------------
def _rotate_towards(head, error: np.ndarray, gain: float = 0.8) -> None:
    """Pan and tilt to move what is at *error* (pixels from the reference) to the reference (figure 7-1)."""
    head.rotate(gain * float(error[0]) / PX_PER_DEG, gain * float(error[1]) / PX_PER_DEG)   # head-rotate
    head.wait()


@behaviour(
    "head-follow",
    objective="Pan and tilt the camera to keep what moves (the hand) at the centre of the view while the hand moves.",
    params=(),
    assumptions=("the hand is in view and moving", "nothing else moves",
                 "the hand does not move too fast to track (10 mm/s)"),
    uses=("find-moving", "head-rotate"),
    failures=("lost the moving hand",),
    section="§4.5, §7.3, figure 7-1", family=_FAMILY, level="ground",
)
def head_follow(ctx) -> int:
    hand, _, head, cam = _devices(ctx, "head-follow")
    w, h = _size(cam)
    ref = np.array([(w - 1) / 2.0, 0.35 * (h - 1)])
    clock = ctx.cell.clock
    steps = 0
    while hand.moving:
        a = _grey_frame(cam)
        waited = 0.0
        mot = None
        # a far camera sees a slow hand move little: wait longer for the second picture until it shows
        while hand.moving and waited < FOLLOW_WAIT:
            clock.sleep(FOLLOW_DT)
            waited += FOLLOW_DT
            mot = _find_moving(a, _grey_frame(cam), level=30, min_area=8)
            if mot is not None and mot.area >= MIN_MOTION:
                break
        if mot is None or mot.area < MIN_MOTION:
            if hand.moving:
                raise ModuleFailure("head-follow", f"lost the moving hand (nothing moved in {FOLLOW_WAIT:.0f} s)")
            break
        _rotate_towards(head, np.asarray(mot.centroid) - ref)
        steps += 1
    return steps


@behaviour(
    "head-look-down",
    objective="Pan and tilt until the hand marker sits at a reference point high in the view, "
              "so that the part under the hand is in the middle (figure 7-2).",
    params=(),
    assumptions=("the hand marker is in view", "the hand is still"),
    uses=("find-hand-marker", "head-rotate"),
    failures=("no hand marker in view", "the marker did not settle at the reference point"),
    section="§4.5, §7.3, figure 7-2", family=_FAMILY, level="ground",
)
def head_look_down(ctx) -> np.ndarray:
    _, _, head, cam = _devices(ctx, "head-look-down")
    w, h = _size(cam)
    loc = np.array([(w - 1) / 2.0, 0.06 * (h - 1)])
    for _ in range(8):
        x = find_hand_marker(ctx)
        err = x - loc
        if float(np.hypot(*err)) < 0.04 * w:
            return x
        _rotate_towards(head, err)
    raise ModuleFailure("head-look-down", "the hand marker did not settle at the reference point in 8 moves")


# --- hand motions while the camera watches ------------------------------------------
def _embed(cam, win, patch) -> np.ndarray:
    size = _size(cam)
    full = np.zeros((size[1], size[0]), np.uint8)
    x, y = win[0], win[1]
    full[y:y + patch.shape[0], x:x + patch.shape[1]] = patch
    return full


def _settle_tips(ctx, servo: Servo) -> None:
    """Fix the fingertip threshold for the tracked moves to come (§8.7) and measure the tips with it.

    The threshold is part way from the background to the dimmer tip, so that
    tracking sees the same blobs it starts from.
    """
    _, _, _, cam = _devices(ctx, "camera-track-tips")
    tips = servo.tips
    win = track_window(tips, _size(cam))
    full = _embed(cam, win, _white_frame(cam, win))
    lo = float(np.median(full[win[1]:win[1] + win[3], win[0]:win[0] + win[2]]))
    tip = min(tips.left.mean, tips.right.mean)
    thr = int(round(lo + 0.45 * max(tip - lo, 1.0)))
    found = []
    for b in (tips.left, tips.right):
        x, y, bw, bh = b.bbox
        t = find_tip(full, (x - bw, y - bh, 3 * bw, 3 * bh), threshold=thr, min_area=2, min_level=0)
        found.append(t if t is not None else b)
    servo.tips = Tips(*sorted(found, key=lambda t: t.centroid[0]))
    servo.threshold = thr


@behaviour(
    "hand-move-track",
    objective="Move the hand by m and keep tracking the fingertips; if the track is lost, stop, "
              "find the hand again and carry on (hand-move-track-improve, §7.6).",
    params=(param("m", "value", doc="(dx, dy, dz) mm in the arm's base frame"),
            param("servo", "value", doc="the Servo state: the fingertips at the start")),
    assumptions=("the camera does not move", "the fingertips are in view"),
    uses=("hand-move-track-improve",),
    failures=("lost track of the fingertips and could not find the hand again",),
    section="§7.3, §7.6, appendix A", family=_FAMILY, level="ground",
    returns="Tips where the hand stopped",
)
def hand_move_track(ctx, m, servo: Servo) -> Tips:
    return hand_move_track_improve(ctx, m, servo)


@behaviour(
    "hand-move-track-improve",
    objective="hand-move-track that survives a lost track: stop the hand, locate it again with find-hand, "
              "and finish the move.",
    params=(param("m", "value", doc="(dx, dy, dz) mm in the arm's base frame"),
            param("servo", "value", doc="the Servo state: the fingertips at the start")),
    assumptions=("the camera does not move", "the hand is empty (find-hand closes the fingers)"),
    uses=("camera-track-tips", "find-hand", "hand-stop"),
    failures=("lost track of the fingertips 3 times in one move",),
    section="§7.6", family=_FAMILY, level="ground",
    returns="Tips where the hand stopped",
)
def hand_move_track_improve(ctx, m, servo: Servo) -> Tips:
    hand, _, _, cam = _devices(ctx, "hand-move-track")
    start = hand.here()
    goal = start.position + np.asarray(m, dtype=float)
    hand.move(*(float(v) for v in m))
    for _ in range(3):
        tips = camera_track_tips(ctx, servo.tips, servo.threshold)
        if tips is not None:
            servo.tips = tips
            return tips
        # §7.6: lost track — stop, find the hand again, continue the previous motion
        hand.stop()
        servo.recoveries += 1
        servo.tips = find_hand(ctx)
        _settle_tips(ctx, servo)
        rest = goal - np.asarray(hand.here().position)
        if float(np.linalg.norm(rest)) < 1e-3:
            return servo.tips
        hand.move(*(float(v) for v in rest))
    raise ModuleFailure("hand-move-track", "lost track of the fingertips 3 times in one move")


@behaviour(
    "hand-move-above",
    objective="Servo the hand in the approach plane until the midpoint of its fingertips is at dest in the image: "
              "move by T⁻¹v, observe the move, update T (equations 4.1-4.5).",
    params=(param("dest", "value", doc="(x, y) image point"),
            param("servo", "value", doc="the Servo state: fingertips and the current estimate of T")),
    assumptions=("the camera does not move", "T is a fair first estimate (from the fingertip vector)"),
    uses=("hand-move-track",),
    failures=("did not converge in 10 moves",),
    section="§4.4.1, §4.4.2, appendix A", family=_FAMILY, level="ground",
    returns="the number of moves made",
)
def hand_move_above(ctx, dest, servo: Servo) -> int:
    dest = np.asarray(dest, dtype=float)
    moves, within2, start_xy = 0, None, None
    for _ in range(MAX_MOVES + 1):
        v = dest - servo.tips.mid
        m = np.linalg.solve(servo.T, v)
        err = float(np.linalg.norm(m))
        if within2 is None and err < 2.0:
            within2 = moves
        if err < MOVE_TOL or float(np.linalg.norm(v)) < PX_TOL:
            break
        if moves == MAX_MOVES:
            if err < 2.0 * MOVE_TOL + 0.5:        # at the centroids' noise floor: as good as it gets
                break
            raise ModuleFailure("hand-move-above", f"did not converge in {MAX_MOVES} moves "
                                                   f"(still {float(np.linalg.norm(v)):.1f} px from the goal)")
        n = float(np.linalg.norm(m))
        if n > 60.0:
            m = m * (60.0 / n)
        here = np.asarray(ctx.cell.hand.here().position[:2])
        if start_xy is None:
            start_xy = here
        if float(np.linalg.norm(here + m - start_xy)) > MAX_TRAVEL:
            raise ModuleFailure("hand-move-above", f"the goal is more than {MAX_TRAVEL:.0f} mm away: "
                                                   "the fingertips or the edge were mistaken")
        before = servo.tips.mid
        hand_move_track(ctx, (float(m[0]), float(m[1]), 0.0), servo)
        seen = servo.tips.mid - before
        moves += 1
        predicted = servo.T @ m
        if moves == 1 and float(seen @ predicted) < 0:
            servo.T = -servo.T          # the camera looks from the other side: the first estimate's sign was wrong
        if float(np.linalg.norm(m)) >= MIN_UPDATE:
            servo.T = sv.update(servo.T, m, seen)   # a shorter move is mostly centroid noise
    servo.moves += moves
    servo.moves_to_2mm = servo.moves_to_2mm or (within2 if within2 is not None else moves)
    return moves


@behaviour(
    "hand-rotate-to-parallel",
    objective="Rotate the hand until its fingertip line is parallel to the part's edge, tracking the fingertips.",
    params=(param("edge", "value", doc="ImageEdge: the part's top edge"),
            param("servo", "value", doc="the Servo state (T maps approach-plane directions to the image)")),
    assumptions=("the hand is empty, above the part", "the camera does not move"),
    uses=("hand-rotate", "camera-track-tips"),
    failures=("not parallel after 8 rotations",),
    section="§4.4.2, §7.3, figure 7-3, appendix A", family=_FAMILY, level="ground",
    returns="the rotation made in all (degrees)",
)
def hand_rotate_to_parallel(ctx, edge: ImageEdge, servo: Servo) -> float:
    hand, _, _, _ = _devices(ctx, "hand-rotate-to-parallel")
    e = sv.plane_direction(servo.T, edge.vector)
    total = 0.0
    gain = 1.0                 # measured turn per commanded degree: T is affine-accurate only, angles are not
    last = None
    for _ in range(8):
        t = sv.plane_direction(servo.T, servo.tips.vector)
        dr = sv.line_angle(t, e)
        if last is not None and abs(last[1]) > 1.0:
            seen = last[0] - dr                       # how much the measured misalignment fell
            gain = min(3.0, max(0.33, seen / last[1])) if seen * last[1] > 0 else gain
        if abs(dr) < 0.8:
            return total
        dr_cmd = dr / gain
        if abs(total + dr) > 65.0:
            raise ModuleFailure("hand-rotate-to-parallel", f"the edge is {total + dr:.0f}° from the fingertips: "
                                                           "the part is turned further than ±45° or the edge is wrong")
        cmd = max(-15.0, min(15.0, 0.8 * dr_cmd))   # damped: the tip centroids jitter by a pixel as the tips turn
        last = (dr, cmd)
        hand.rotate(cmd)
        tips = camera_track_tips(ctx, servo.tips, servo.threshold)
        if tips is None:
            hand.wait()
            servo.recoveries += 1
            servo.tips = find_hand(ctx)
            _settle_tips(ctx, servo)
            tips = servo.tips
        servo.tips = tips
        servo.rotations += 1
        total += cmd
    t = sv.plane_direction(servo.T, servo.tips.vector)
    if abs(sv.line_angle(t, e)) < 2.5:
        return total
    raise ModuleFailure("hand-rotate-to-parallel", "not parallel to the edge after 8 rotations")


# --- the part ----------------------------------------------------------------------------
@behaviour(
    "find-part",
    objective="Look for a part underneath the hand and return its top edge: find the hand, threshold a window "
              "below it, take the object nearest the hand, its top corner and the edge there most parallel "
              "to the fingertips; up to 3 tries.",
    params=(),
    assumptions=("the camera aims at the part (head-look-down)", "the part is near the hand and does not overlap "
                 "other parts in the picture", "the part stands out from the dark table"),
    uses=("find-hand", "get-blocks"),
    failures=("no good edge below the hand in 3 tries", "low contrast: the part does not stand out from the table"),
    section="§4.3, §4.6, §4.8, §7.3, appendix A", family=_FAMILY, level="ground",
    returns="PartView (top corner, the chosen edge and the other edge at the corner)",
)
def find_part(ctx) -> PartView:
    _, _, _, cam = _devices(ctx, "find-part")
    W, Hh = _size(cam)
    cube = ctx.cube
    why = "nothing below the hand"
    for _attempt in range(3):
        tips, closed, opened = _hand_pictures(ctx)
        s = tips.span / (ctx.cell.gripper.width + FINGER_THICKNESS)      # px per mm at the hand
        mid = tips.mid
        # Where the top should be: 2h below the fingertips.  The marker is MARKER_HEIGHT above them, so
        # the image of "down" is known before the hand has moved; a part lying further off (behind, in
        # the picture higher up) is told apart by that.
        up = find_hand_marker(ctx) - mid
        expect = mid - up * (2 * H / MARKER_HEIGHT)
        x0 = int(max(0, expect[0] - 90 * s))
        x1 = int(min(W, expect[0] + 90 * s))
        y0 = int(max(0, min(expect[1] - 50 * s, mid[1] - 20 * s)))   # a steep view puts the part up by the tips
        y1 = int(min(Hh, expect[1] + 170 * s))
        if x1 - x0 < 8 or y1 - y0 < 8:
            why = "the view below the hand is outside the picture"
            continue
        win = (x0, y0, x1 - x0, y1 - y0)
        g = without_fingers(tips, closed, opened)
        sub = g[y0:y1, x0:x1]
        lo, hi = np.percentile(sub, (50, 99))
        if hi - lo < MIN_CONTRAST:
            raise ModuleFailure("find-part", f"low contrast: the part does not stand out from the table "
                                             f"({hi - lo:.0f} grey levels)")
        w = int(min(10, max(3, round(cube * s / 3.0))))     # the corner filter's worm, scaled to the cube (§8.5)
        scene = analyse(g, window=win, min_area=(0.3 * cube * s) ** 2, w=w, a=0.7 * w)
        best, best_d = None, math.inf
        for o in scene.objects:
            if len(o.corners) < 3:
                continue
            ys = o.boundary[:, 1]
            if int(ys.min()) <= y0 + 1:           # cut by the window: another part behind, or the hand
                continue
            i = int(np.argmin(o.corners[:, 1]))
            top = o.corners[i].astype(float)
            dist = float(np.hypot(*(top - expect)))
            if dist < best_d:
                best, best_d, best_i = o, dist, i
        if best is None:
            why = "no object below the hand"
            continue
        pair = top_edges(best, best_i, 0.35 * cube * s, 0.6 * cube * s)
        if pair is None:
            why = "the object below the hand has no corners"
            continue
        u = tips.vector
        def tilt(e: ImageEdge) -> float:
            return abs(sv.line_angle(u, e.vector))
        a, b = sorted(pair, key=tilt)
        if not (0.35 * cube * s <= a.length <= 2.6 * cube * s) or tilt(a) > 80.0:
            why = f"no good edge (length {a.length:.0f} px, {tilt(a):.0f}° from the fingertips)"
            continue
        good_b = 0.35 * cube * s <= b.length <= 2.6 * cube * s
        return PartView(tuple(best.corners[best_i].astype(float)), a, b if good_b else None, tips, scene.threshold)
    raise ModuleFailure("find-part", f"no good edge below the hand in 3 tries ({why})")


def _span_or_zero(ctx) -> float:
    try:
        return find_hand(ctx).span
    except ModuleFailure:
        return 0.0


@behaviour(
    "hand-face-camera",
    objective="Turn the hand about the vertical so that the camera sees its fingers head-on: the fingertips' "
              "image span is largest then (it goes as the cosine of the angle off head-on).",
    params=(),
    assumptions=("the hand is empty, still and in view", "the camera is within ±90° of head-on"),
    uses=("find-hand", "hand-rotate"),
    failures=("the fingertips are not seen at any of the trial turns",),
    section="beyond the thesis (§4.4 assumes the camera within ±15° of head-on; §4.8: the camera pans ±20°)",
    family=_FAMILY, level="ground",
    returns="the turn made (degrees)",
)
def hand_face_camera(ctx) -> float:
    """Why: the camera stays where the RTX stands while the hand goes to parts far to the side; seen from
    45° off head-on the fingertips shrink and, near 90°, hide one behind the other (§4.7's failure).
    Three trial turns (0, ±30°) fit the squared span (:func:`_face_turn`); when a trial loses the fingertips,
    three more (±60°, 90°) are made and the fit uses those where they were seen.  A turn of up to 90° is
    harmless: ``reach`` reports the part's yaw modulo a quarter turn (a cube's top face is square)."""
    hand = ctx.cell.hand
    phis = (0.0, FACE_TRIAL, -FACE_TRIAL)
    spans = []
    at = 0.0
    for phi in phis:
        hand.rotate(phi - at)
        hand.wait()
        at = phi
        spans.append(_span_or_zero(ctx))
    if min(spans) <= 0.0:
        # a trial lost the fingertips (one behind the other, or too small): the camera is well off head-on;
        # look further round, so that the fit has three trials where the tips were seen
        for phi in (2 * FACE_TRIAL, -2 * FACE_TRIAL, 3 * FACE_TRIAL):
            hand.rotate(phi - at)
            hand.wait()
            at = phi
            phis += (phi,)
            spans.append(_span_or_zero(ctx))
    if max(spans) <= 0.0:
        hand.rotate(-at)
        hand.wait()
        raise ModuleFailure("hand-face-camera", "the fingertips are not seen at any of the trial turns")
    best = _face_turn(phis, spans)
    hand.rotate(best - at)
    hand.wait()
    return best


def _face_turn(phis, spans) -> float:
    """The turn (degrees, within ±90°) that shows the fingertips head-on, from their spans at trial turns *phis*.

    The image of the fingertip vector (the hand's y axis times the span) seen from elevation ε, at an
    angle α off head-on, has length S·√(cos²α + sin²ε·sin²α); its square is linear in
    (1, cos 2φ, sin 2φ) for a turn φ, so three trials fix it and its largest value is at
    φ = ½·atan2(c₂, c₁).  Unlike a cosine fit, this sees that a camera 90° off head-on (which shows the
    two ±30° trials alike) wants a quarter turn, and that from overhead no turn is needed.  A trial
    where the fingertips were not found is left out of the fit.
    """
    seen = [(f, sp) for f, sp in zip(phis, spans) if sp > 0.0]
    if len(seen) < 3:
        return max(-FACE_MAX, min(FACE_MAX, max(seen, key=lambda t: t[1])[0]))   # too few to fit: the best trial
    sq = np.asarray([sp for _, sp in seen], float) ** 2
    A = np.array([[1.0, math.cos(math.radians(2 * f)), math.sin(math.radians(2 * f))] for f, _ in seen])
    c0, c1, c2 = np.linalg.lstsq(A, sq, rcond=None)[0]
    amp = float(np.hypot(c1, c2))
    best = 0.5 * math.degrees(math.atan2(c2, c1))
    if spans[0] <= 0.0 and amp < FACE_FLAT * max(c0, 1e-9):
        # seen from nearly overhead the span hardly changes, so the fit is noise; but the untouched hand
        # lost a fingertip (one behind the other: side-on): the trial furthest round shows them apart
        best = max((f for f, _ in seen), key=abs)
    head_on = math.sqrt(max(c0 + amp, 0.0))
    if abs(best) < FACE_MIN or spans[0] >= FACE_GOOD * max(head_on, max(spans)):
        return 0.0             # already nearly head-on (or the view is steep and the span says little)
    return max(-FACE_MAX, min(FACE_MAX, best))


# --- the strategy ------------------------------------------------------------------------
@behaviour(
    "meeting",
    objective="Bring the hand and the camera to their meeting place and check that the camera sees the hand.",
    params=(),
    assumptions=("the meeting place is known to both robots in their own frames (§4.8)",),
    uses=("hand-move-to", "head-move-to", "find-hand-marker", "find-hand"),
    failures=("the camera cannot see the hand marker", "find-fingertips: the fingertips are too small in the image"),
    section="§4.8, §7.3, appendix A", family=_FAMILY, level="ground",
)
def meeting(ctx) -> np.ndarray:
    hand, _, head, _ = _devices(ctx, "meeting")
    hand.move_to(ctx.cell.locations.get("meeting", MEETING))
    head.move_to("home")
    hand.wait()
    head.wait()
    try:
        loc = find_hand_marker(ctx)
    except ModuleFailure:
        raise ModuleFailure("meeting", "the camera cannot see the hand marker at the meeting place") from None
    find_hand(ctx)      # and the fingertips are big enough to track (§4.7: not with a wide-angle lens)
    return loc


@behaviour(
    "head-follow-hand-to",
    objective="Move the hand to above p while the camera follows it, then aim the camera at the part below the hand.",
    params=(param("p", "transform", "in", "the part's nominal location"),),
    assumptions=("the camera sees the hand at the start (meeting)",),
    uses=("find-hand-marker", "hand-move-to", "head-follow", "head-look-down", "hand-face-camera"),
    failures=("lost the moving hand", "no hand marker in view"),
    section="§4.5, §7.3, appendix A", family=_FAMILY,
)
def head_follow_hand_to(ctx, p: Transform) -> None:
    hand, _, _, _ = _devices(ctx, "head-follow-hand-to")
    find_hand_marker(ctx)
    x, y, z = p.position
    hand.move_to(Transform.xyz_rz(x, y, z + 2 * H, p.yaw))
    head_follow(ctx)
    hand.wait()
    head_look_down(ctx)
    hand_face_camera(ctx)      # ours: the RTX stays put, so far to the side the fingers are seen obliquely


def _touch(ctx, top: float) -> float:
    """Lower the closed fingers from just above *top* until they meet something; the tool point's height then."""
    hand = ctx.cell.hand
    hand.move(0.0, 0.0, -(hand.here().position[2] - (top + TIP_LENGTH / 2.0 - PROBE_DEPTH)))
    hand.wait()
    return float(hand.here().position[2])


@behaviour(
    "hand-move-down-close",
    objective="Feel for the part's top with the closed fingers (the z axis is force limited): confirm that the "
              "hand is over the grasped cube's top face, or step towards the camera until it is.",
    params=(param("top", "value", doc="the height of the part's top face (mm), from the plan's location"),
            param("inward", "value", doc="unit approach-plane direction towards the camera (base frame)")),
    assumptions=("the hand is empty, a few mm above the top edge the camera chose",
                 "the topmost cube is the grasped one (SOMASS presents parts so, §4.6)"),
    uses=("hand-move", "close-fingers"),
    failures=("touched something well above the part's top", "no top face within reach towards the camera"),
    section="§4.4.1 (hand-move-down-close), beyond the thesis: figure 4-15's hidden edge", family=_FAMILY,
    level="ground",
    returns="mm the hand had to step towards the camera to find the top face (0 when the camera's edge was right)",
)
def hand_move_down_close(ctx, top: float, inward: np.ndarray) -> float:
    """Why: a cube lying *behind* the handle can rise above its far edge in the picture (a steep view of
    the ell); its edge then looks like the top edge, and no silhouette can tell the two apart.  The hand
    can: its z axis stops on whatever the closed fingers meet (DESIGN §5)."""
    hand, gripper, _, _ = _devices(ctx, "hand-move-down-close")
    hand.wait()
    gripper.close()
    gripper.wait()
    start = hand.here()
    above = top + TIP_LENGTH / 2.0 + PROBE_CLEAR
    hand.move(0.0, 0.0, above - start.position[2])
    hand.wait()
    stepped = 0.0
    try:
        while True:
            z = _touch(ctx, top)
            if z > top + TIP_LENGTH / 2.0 + TOUCH_TOL:
                raise ModuleFailure("hand-move-down-close", f"touched something {z - top - TIP_LENGTH / 2.0:.0f} mm "
                                                            "above the part's top")
            if z > top + TIP_LENGTH / 2.0 - TOUCH_TOL:
                return stepped
            if stepped >= MAX_STEP_IN:
                raise ModuleFailure("hand-move-down-close", f"no top face within {MAX_STEP_IN:.0f} mm towards the camera")
            hand.move(0.0, 0.0, above - z)
            hand.wait()
            hand.move(float(inward[0]) * PROBE_STEP, float(inward[1]) * PROBE_STEP, 0.0)
            hand.wait()
            stepped += PROBE_STEP
    finally:
        hand.move(0.0, 0.0, above - hand.here().position[2])
        hand.wait()
        gripper.open()
        gripper.wait()


def _feel_across(ctx, top: float, across: np.ndarray) -> float | None:
    """With the closed fingers over the top face, step each way along *across* until they come off it.

    Returns how far the face's middle is from the start along *across* (mm), or None if the fingers
    were not on the face to begin with.  The closed fingertips' footprint is FINGER_THICKNESS either side.
    """
    hand, gripper, _, _ = _devices(ctx, "hand-move-down-close")
    gripper.close()
    gripper.wait()
    above = top + TIP_LENGTH / 2.0 + PROBE_CLEAR
    start = np.asarray(hand.here().position[:2])
    ends = []
    try:
        for sign in (1.0, -1.0):
            n = 0
            while n * PROBE_STEP <= 2.0 * ctx.cube:
                z = _touch(ctx, top)
                hand.move(0.0, 0.0, above - hand.here().position[2])
                hand.wait()
                if z < top + TIP_LENGTH / 2.0 - TOUCH_TOL:
                    break
                hand.move(*(sign * PROBE_STEP * across), 0.0)
                hand.wait()
                n += 1
            if n == 0:
                return None
            ends.append(sign * ((n - 0.5) * PROBE_STEP + FINGER_THICKNESS))
            back = start - np.asarray(hand.here().position[:2])
            hand.move(float(back[0]), float(back[1]), 0.0)
            hand.wait()
    finally:
        gripper.open()
        gripper.wait()
    return 0.5 * (ends[0] + ends[1])


@behaviour(
    "hand-approach",
    objective="Move the hand close to the part's top edge: down h, servo to the approach point, rotate parallel "
              "to the edge, down near the part, servo to the near point.",
    params=(param("edge", "value", doc="PartView from find-part"),),
    assumptions=("the hand is 2h above the part's top", "the camera does not move", "the part's height is known"),
    uses=("hand-move-track", "hand-move-above", "hand-rotate-to-parallel", "hand-move-down-close"),
    failures=("the camera is near the horizontal", "hand-move-above did not converge"),
    section="§4.4.1, §7.3, figure 4-10, appendix A", family=_FAMILY, level="ground",
    returns="ReachResult: the hand's final x, y, yaw and the grasped cube's centre",
)
def hand_approach(ctx, view: PartView) -> ReachResult:
    hand, gripper, _, cam = _devices(ctx, "hand-approach")
    servo = Servo(view.tips)
    top = float(hand.here().position[2]) - 2 * H           # head-follow-hand-to left the hand 2h above the top
    _settle_tips(ctx, servo)
    # down half the height: the image of a known vertical move (§4.4.1, hand-move-down-half)
    m0 = servo.tips.mid
    hand_move_track(ctx, (0.0, 0.0, -H), servo)
    down = servo.tips.mid - m0
    span = gripper.width + FINGER_THICKNESS
    # T₁: the descent's image gives the elevation only roughly (cos is flat near 0°); the servo refines it
    view_el = sv.elevation(servo.tips.vector, span, down, H)
    rough = sv.Elevation(view_el.scale, max(view_el.sin, 0.25), view_el.cos)
    yaw = hand.here().yaw
    servo.T = sv.first_estimate(servo.tips.vector, span, rough, yaw)
    # choose the edge again through T: the ±40° extension (figure 4-15)
    edge, chose = view.edge, "fingertips"
    if view.other is not None:
        ay = sv.hand_axes(yaw)[1]
        ta = abs(sv.line_angle(ay, sv.plane_direction(servo.T, view.edge.vector)))
        tb = abs(sv.line_angle(ay, sv.plane_direction(servo.T, view.other.vector)))
        if tb < ta:
            edge, chose = view.other, "map"
    a = edge.midpoint - down                       # the approach point: h above the edge's midpoint
    servo.first_moves = hand_move_above(ctx, a, servo)
    # the refined T tells the elevation well: the foreshortening of the hand's x against its y (§4.4.3, §4.7)
    ax0, ay0 = sv.hand_axes(yaw)
    sin_el = min(1.0, float(np.linalg.norm(servo.T @ ax0)) / max(float(np.linalg.norm(servo.T @ ay0)), 1e-9))
    elevation = math.degrees(math.asin(sin_el))
    if elevation < MIN_ELEVATION:
        raise ModuleFailure("hand-approach", f"the camera is near the horizontal (about {elevation:.0f}° down): "
                                             "the approach plane is seen edge-on (§4.7)")
    hand_rotate_to_parallel(ctx, edge, servo)
    # down close to the near point, then servo to it
    m1 = servo.tips.mid
    hand_move_track(ctx, (0.0, 0.0, -(H - NEAR)), servo)
    down2 = servo.tips.mid - m1
    # The edge's midpoint again, now that T is known: half a cube along the edge from the top corner (the
    # outline's most reliable point), rather than halfway to a far corner that noise or a neighbour can move.
    along = sv.plane_direction(servo.T, edge.vector)
    mid_px = np.asarray(edge.start, float) + servo.T @ (0.5 * ctx.cube * along)
    b = mid_px - down2 * (NEAR / (H - NEAR))
    hand_move_above(ctx, b, servo)
    # The servo put the centre of the fingertips' *visible* faces over the edge's midpoint; the tool
    # point is behind it, as seen from the camera (the hand's own geometry).  The grasped cube's
    # centre is then half a cube inward from the edge: the side the camera is on.
    here = hand.here()
    ax, ay = sv.hand_axes(here.yaw)
    toward = sv.plane_direction(servo.T, np.array([0.0, 1.0]))        # image-down: towards the camera
    edge_mid = np.asarray(here.position[:2]) + sv.visible_tip_offset(toward, ax, ay, TIP_WIDTH, FINGER_THICKNESS)
    inward = ax if float((servo.T @ ax)[1]) > 0 else -ax
    # feel for the top: was the camera's edge the grasped cube's? (a cube behind it can hide it)
    stepped = hand_move_down_close(ctx, top, inward)
    if stepped > 0:
        # The closed fingers' leading side met the top face's far edge within the last step.  The edge the
        # camera took was another cube's, so its middle does not say where the face is sideways either:
        # feel across the face for its sides.
        probe = np.asarray(hand.here().position[:2])
        edge_mid = probe + (TIP_WIDTH / 2.0 - PROBE_STEP / 2.0) * inward
        hand.move(*(float(v) for v in (FEEL_IN * inward)), 0.0)
        hand.wait()
        side = _feel_across(ctx, top, ay)
        if side is not None:
            edge_mid = edge_mid + side * ay
        back = edge_mid - np.asarray(hand.here().position[:2])
        hand.move(float(back[0]), float(back[1]), 0.0)
        hand.wait()
    cx, cy = edge_mid + 0.5 * ctx.cube * inward
    return ReachResult(float(cx), float(cy), float(here.yaw), servo.moves, servo.first_moves, servo.moves_to_2mm,
                       servo.rotations, servo.recoveries, elevation, chose)


def reach_run(ctx, p: Transform) -> ReachResult:
    """``reach``'s strategy (§7.3), returning what it found; :func:`reach` writes it back into the plan."""
    hand = ctx.cell.hand
    speed = hand.speed
    try:
        meeting(ctx)
        hand.speed = SPEED
        head_follow_hand_to(ctx, p)
        view = find_part(ctx)
        result = hand_approach(ctx, view)
    finally:
        hand.speed = speed
    return replace(result, yaw=sv.nearest_yaw(result.yaw, p.yaw))


@behaviour(
    "reach",
    objective="Move the hand to the nominal position of part p, locate the part with the camera, "
              "then move the hand to it; update p to where the part really is.",
    params=(param("p", "transform", "inout", "the part's nominal location; updated to its observed location"),),
    assumptions=("the part lies within ±30 mm and ±40° of p (§4.8; the thesis's limit was ±15°)",
                 "the camera can see the hand at the meeting place",
                 "the part stands out from the dark table",
                 "the camera looks at the fingers roughly head-on, from the hand's −x side (§4.4)"),
    uses=("meeting", "head-follow-hand-to", "find-part", "hand-approach"),
    failures=("meeting: the camera cannot see the hand marker",
              "find-part: no good edge below the hand in 3 tries",
              "find-part: low contrast",
              "find-fingertips: the fingertips are too small in the image",
              "hand-approach: the camera is near the horizontal"),
    section="§4.4-4.6, §7.3, appendix A",
    family=_FAMILY,
)
def reach(ctx, p):
    nominal = p.get()
    r = reach_run(ctx, nominal)
    x, y, z = nominal.position
    p.set(Transform.xyz_rz(r.x, r.y, z, r.yaw))
    ctx.log(f"reach: part at x {r.x:.1f} y {r.y:.1f} yaw {r.yaw:.1f} after {r.moves} moves")
    return r
