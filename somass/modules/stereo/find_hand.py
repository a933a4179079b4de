"""Finding and following the hand in both cameras (thesis §5.4, §7.4, appendix A ``find-hand-stereo``).

``find-hand-stereo`` is "the same as find-hand but do both cameras"
(appendix A): the fingers close and open, and what changed between the two
pictures is where the fingertips are (§4.6), in each camera.  The white blobs
there are the tips.  ``locate-hand-stereo`` follows them after a move: the
white blobs nearest where they were (look-and-move, §7.3).
"""
from __future__ import annotations

import math

import numpy as np

from somass.modules.single.views import white
from somass.modules.stereo.design import CAMERAS, FAMILY, MIN_TIP_AREA, WHITE_LEVEL
from somass.modules.stereo.devices import frames, motor_arm
from somass.modules.stereo.seeing import nearest, spread, white_blobs, white_mask
from somass.modules.stereo.views import CameraTips, StereoHand
from somass.registry import ModuleFailure, behaviour, param
from somass.vision.blobs import find_blobs

CHANGE_LEVEL = 40       #: grey levels of change (white paint moved) that count as a fingertip having moved there
#: pixels: how far a tip may have moved in the image between two looks (a servo move of the hand, at most
#: some 60 mm at 70 cm, is about 80 px; the tracking takes the nearest white blob within this)
TRACK_RADIUS = 120.0
#: pixels: two tracked tips closer than this are one blob (one fingertip in front of the other)
MERGED = 4.0


def _pair(blobs, mask) -> CameraTips:
    a, b = sorted(blobs[:2], key=lambda t: t.centroid[0])
    return CameraTips(tuple(a.centroid), tuple(b.centroid), spread(mask, a), spread(mask, b))


@behaviour(
    "find-hand-stereo",
    objective="Locate the hand in both cameras: close and open the fingers, and in each camera take the two "
              "white blobs where the pictures changed.",
    assumptions=("the hand is empty, still and in view of both cameras", "nothing else moves meanwhile",
                 "the fingertips are white, and nothing else white is in view"),
    uses=("close-fingers", "open-fingers"),
    failures=("the fingers did not show moving in a camera", "fewer than two fingertips in a camera"),
    requires=("hand-empty",), ensures=("camera-sees-hand",),
    knows=("size: the fingertips' white blobs",), senses=("stereo-cameras", "finger-sensor"), coupling="sense-once",
    section="§5.4, §7.4, appendix A", family=FAMILY, level="ground",
    returns="StereoHand, fingers open",
)
def find_hand_stereo(ctx) -> StereoHand:
    motor_arm(ctx, "find-hand-stereo").wait()
    ctx.call("close-fingers")
    closed = frames(ctx)
    ctx.call("open-fingers")
    opened = frames(ctx)
    tips = {}
    for cam in CAMERAS:
        wo, wc = white(opened[cam]), white(closed[cam])
        # the white paint that is where it was not with the fingers closed: the open fingertips
        moved = ((wo.astype(np.int16) - wc.astype(np.int16)) > CHANGE_LEVEL) & (wo > WHITE_LEVEL)
        seeds = find_blobs(moved.astype(np.uint8), min_area=2)
        if not seeds:
            raise ModuleFailure("find-hand-stereo", f"the fingers did not show moving in the {cam} camera "
                                                      "(is the hand in its view?)")
        blobs = white_blobs(opened[cam])
        near = []
        for sd in seeds[:2]:
            b = nearest([x for x in blobs if x not in near], sd.centroid, 2.0 * math.sqrt(sd.area) + 8.0)
            if b is not None:
                near.append(b)
        if len(near) < 2:
            raise ModuleFailure("find-hand-stereo", f"found {len(near)} fingertip(s) in the {cam} camera, expected 2")
        tips[cam] = _pair(near, white_mask(opened[cam]))
    return StereoHand(tips)


@behaviour(
    "locate-hand-stereo",
    objective="Find the fingertips again in both cameras after a move: the white blobs nearest where they were.",
    params=(param("hand", "value", doc="StereoHand: where the fingertips were"),
            param("expect", "value", doc="the image change (x_L, x_R, y_L, y_R) the move should have made, or None"),),
    assumptions=("the hand is empty with its fingers open", "it moved less than the tracking radius in the images",
                 "where one fingertip hides the other, the one blob seen is both"),
    failures=("lost the fingertips in a camera",),
    requires=("camera-sees-hand",),
    knows=("threshold: the tracking radius",), senses=("stereo-cameras",), coupling="perception",
    section="§5.4, §7.3", family=FAMILY, level="ground",
    returns="StereoHand where the hand is now",
)
def locate_hand_stereo(ctx, hand: StereoHand, expect=None) -> StereoHand:
    motor_arm(ctx, "locate-hand-stereo").wait()
    got = frames(ctx)
    tips = {}
    for cam in CAMERAS:
        blobs = [b for b in white_blobs(got[cam]) if b.area >= MIN_TIP_AREA]
        was = hand.tips[cam]
        shift = np.zeros(2) if expect is None else np.asarray(expect, dtype=float)[[0, 2] if cam == CAMERAS[0] else [1, 3]]
        a = nearest(blobs, np.asarray(was.left) + shift, TRACK_RADIUS)
        b = nearest([x for x in blobs if x is not a], np.asarray(was.right) + shift, TRACK_RADIUS)
        if a is None and b is None:
            raise ModuleFailure("locate-hand-stereo", f"lost the fingertips in the {cam} camera "
                                                      f"({len(blobs)} white blob(s) in view)")
        if a is None or b is None or math.dist(a.centroid, b.centroid) < MERGED:
            # one tip hides the other (the hand turned edge-on to this camera): their union's centroid is still
            # the tool point's image, though the fingertip line is not seen here
            one = a or b
            tips[cam] = CameraTips(tuple(one.centroid), tuple(one.centroid))
        else:
            tips[cam] = _pair([a, b], white_mask(got[cam]))
    return StereoHand(tips)
