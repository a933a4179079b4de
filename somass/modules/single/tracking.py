"""Keeping the fingertips located while the hand moves (thesis §4.6, §7.3, §7.6, §8.7, appendix A).

The camera does not move while the hand does.  Each cycle grabs two small
windows, one round each fingertip where it was, and takes the most similar
white blob in each (``camera-track-tips``); the threshold is found once, at
the start (§8.7), so that tracking sees the same blobs it started from.  A
lost track is recovered by stopping, finding the hand again and finishing the
move (``hand-move-track-improve``, §7.6).
"""
from __future__ import annotations

import numpy as np

from somass.modules.single.design import FAMILY
from somass.modules.single.hand import BLOB_MIN_AREA, TIP_WINDOW
from somass.modules.single.pictures import embed, rig, size, white_frame
from somass.modules.single.views import Servo, Tips, track_window
from somass.registry import ModuleFailure, behaviour, param
from somass.vision.fingertips import find_tip, track_fingertips

TRACK_DT = 0.08         #: s per fingertip-tracking cycle (12.5 Hz for small windows, §6.9)
#: The share of a tracking cycle the windowed grab itself takes (the grab advances the clock by the rest's
#: complement): set by hand with the first reach (commit db07de9), not fitted.
GRAB_SHARE = 1.0 / 16.0
TRACK_BOX_MIN = 24      #: pixels: the smallest side of a fingertip's tracking window
TRACK_BOX_SCALE = 2.5   #: a tracking window's side in fingertip-box sides (room for one cycle's motion at 10 mm/s)
TRACK_SIMILARITY = 0.2  #: the least similarity (area and brightness) of a blob to the tip it continues
#: Where the tracking threshold sits, from the window's background (its median) to the dimmer fingertip:
#: below halfway, so that the tips' darker edges stay in the blobs tracking compares (set by hand, db07de9).
THRESHOLD_SHARE = 0.45
MIN_TIP_CONTRAST = 1.0  #: grey levels: the tip-to-background difference is taken as at least this
TRACK_TRIES = 3         #: hand-move-track-improve gives up after losing the track this many times in one move
ARRIVED = 1e-3          #: mm: a recovered move this close to its goal is finished


def _track_once(cam, tips: Tips, threshold: int) -> Tips | None:
    frame = size(cam)
    win = track_window(tips, frame)
    full = embed(cam, win, white_frame(cam, win))
    box = tuple(int(max(TRACK_BOX_MIN, TRACK_BOX_SCALE * max(b.bbox[2], b.bbox[3]))) for b in (tips.left,))
    found = track_fingertips(full, (tips.left, tips.right), threshold, size=(box[0], box[0]),
                             min_similarity=TRACK_SIMILARITY)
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
    knows=("size: small windows round each fingertip", "threshold: the fingertip threshold found at the start"),
    senses=("camera",), coupling="perception",
    section="§4.6, §7.3, appendix A", family=FAMILY, level="ground",
    returns="Tips where the hand stopped, or None when the track is lost",
)
def camera_track_tips(ctx, p: Tips, threshold: int) -> Tips | None:
    hand, _, _, cam = rig(ctx)
    clock = ctx.cell.clock
    tips = p
    while True:
        was_moving = hand.moving
        clock.sleep(TRACK_DT * (1.0 - GRAB_SHARE))
        tips = _track_once(cam, tips, threshold)
        if tips is None:
            return None
        if not was_moving:
            return tips


def settle_tips(ctx, servo: Servo) -> None:
    """Fix the fingertip threshold for the tracked moves to come (§8.7) and measure the tips with it.

    The threshold is part way from the background to the dimmer tip, so that
    tracking sees the same blobs it starts from.
    """
    _, _, _, cam = rig(ctx)
    tips = servo.tips
    win = track_window(tips, size(cam))
    full = embed(cam, win, white_frame(cam, win))
    lo = float(np.median(full[win[1]:win[1] + win[3], win[0]:win[0] + win[2]]))
    tip = min(tips.left.mean, tips.right.mean)
    thr = int(round(lo + THRESHOLD_SHARE * max(tip - lo, MIN_TIP_CONTRAST)))
    found = []
    pad = (TIP_WINDOW - 1) // 2
    for b in (tips.left, tips.right):
        x, y, bw, bh = b.bbox
        t = find_tip(full, (x - pad * bw, y - pad * bh, TIP_WINDOW * bw, TIP_WINDOW * bh), threshold=thr,
                     min_area=BLOB_MIN_AREA, min_level=0)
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
    requires=("camera-sees-hand",),
    senses=("camera",), coupling=("tracking", "each frame while the hand moves", "the move ends"),
    section="§7.3, §7.6, appendix A", family=FAMILY, level="ground",
    returns="Tips where the hand stopped",
)
def hand_move_track(ctx, m, servo: Servo) -> Tips:
    return ctx.call("hand-move-track-improve", m, servo)


@behaviour(
    "hand-move-track-improve",
    objective="hand-move-track that survives a lost track: stop the hand, locate it again with find-hand, "
              "and finish the move.",
    params=(param("m", "value", doc="(dx, dy, dz) mm in the arm's base frame"),
            param("servo", "value", doc="the Servo state: the fingertips at the start")),
    assumptions=("the camera does not move", "the hand is empty (find-hand closes the fingers)"),
    uses=("camera-track-tips", "find-hand", "hand-stop"),
    failures=("lost track of the fingertips 3 times in one move",),
    requires=("camera-sees-hand", "hand-empty"),
    senses=("camera",), coupling=("tracking", "each frame while the hand moves; find-hand when the track is lost",
                                 "the move ends"),
    section="§7.6", family=FAMILY, level="ground",
    returns="Tips where the hand stopped",
)
def hand_move_track_improve(ctx, m, servo: Servo) -> Tips:
    hand, _, _, _ = rig(ctx)
    start = hand.here()
    goal = start.position + np.asarray(m, dtype=float)
    hand.move(*(float(v) for v in m))
    for _ in range(TRACK_TRIES):
        tips = ctx.call("camera-track-tips", servo.tips, servo.threshold)
        if tips is not None:
            servo.tips = tips
            return tips
        # §7.6: lost track — stop, find the hand again, continue the previous motion
        ctx.call("hand-stop")
        servo.recoveries += 1
        servo.tips = ctx.call("find-hand")
        settle_tips(ctx, servo)
        rest = goal - np.asarray(hand.here().position)
        if float(np.linalg.norm(rest)) < ARRIVED:
            return servo.tips
        hand.move(*(float(v) for v in rest))
    raise ModuleFailure("hand-move-track", f"lost track of the fingertips {TRACK_TRIES} times in one move")
