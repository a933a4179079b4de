"""head-find-view: move the camera to a view the single-camera strategy can work with (thesis §4.4, §4.5, §4.7).

The thesis arranged the cell so that the camera saw every part from 25-50°
above (§4.4.3's range) and noted that "near the vertical (top view) the
fingers of the hand are more likely to be obscured" (§4.7).  A camera on a
robot need not be arranged: the RTX carries it (§4.5), so when it finds
itself over the hand it moves back until the view is low enough.

It learns the view from the hand alone, as the servo does (§4.2, §4.4.2): two
small known moves of the hand across the table show, in the marker's image,
the image of the table's plane near the hand, T; the direction along the line
of sight is foreshortened by the sine of the elevation, the one across it not.
Nothing tells it where the camera is.
"""
from __future__ import annotations

import math

import numpy as np

from somass.modules.single.design import FAMILY, PX_PER_DEG
from somass.modules.single.pictures import rig, size
from somass.registry import ModuleFailure, behaviour

#: degrees: the steepest view head-find-view accepts, the top of §4.4.3's 25-50° (steeper, the hand above
#: the part hides its top edge, and cubes behind the grasped one rise above it in the picture)
VIEW_STEEP = 50.0
VIEW_STEP = 150.0       #: mm the camera moves back per step (about 10° at the default cell's 0.8 m)
VIEW_MOVES = 6          #: steps before head-find-view gives up (900 mm in all)
VIEW_PROBE = 20.0       #: mm the hand moves along x and then y to show the table's image near it
#: mm/s of those moves: nothing is tracked while they are made, so they need not keep to reach's 10 mm/s
#: (§4.8: that speed is set by the vision's tracking; zpatget moves at 50-100 mm/s)
PROBE_SPEED = 50.0
CENTRE_TOL = 0.1        #: the marker is centred when within this share of the width of the middle
CENTRE_TRIES = 3        #: look-and-move tries to centre the marker before probing
LOOK_TRIES_STEEP = 2    #: a steep view may keep head-look-down from settling; so many tries to recover


def view_of_hand(ctx) -> tuple[float, float]:
    """The camera's elevation seen from the hand (degrees) and its image scale there (pixels per mm).

    The marker is first brought to the middle of the view, so that the two
    probing moves keep it in sight; head-look-down is the caller's to redo.
    """
    hand, _, _, cam = rig(ctx)
    w, h = size(cam)
    centre = np.array([(w - 1) / 2.0, (h - 1) / 2.0])
    for _ in range(CENTRE_TRIES):
        err = ctx.call("find-hand-marker") - centre
        if float(np.hypot(*err)) < CENTRE_TOL * w:
            break
        ctx.call("head-rotate", float(err[0]) / PX_PER_DEG, float(err[1]) / PX_PER_DEG)
    pts = [ctx.call("find-hand-marker")]
    speed = hand.speed
    hand.speed = PROBE_SPEED
    try:
        for dx, dy in ((VIEW_PROBE, 0.0), (0.0, VIEW_PROBE)):
            ctx.call("hand-move", dx, dy, 0.0)
            hand.wait()
            pts.append(ctx.call("find-hand-marker"))
        ctx.call("hand-move", -VIEW_PROBE, -VIEW_PROBE, 0.0)
        hand.wait()
    finally:
        hand.speed = speed
    T = np.column_stack([pts[1] - pts[0], pts[2] - pts[1]]) / VIEW_PROBE
    big, small = np.linalg.svd(T, compute_uv=False)
    if big <= 0.0:
        raise ModuleFailure("head-find-view", "the hand marker did not move in the picture when the hand moved")
    return math.degrees(math.asin(min(1.0, float(small / big)))), float(big)


@behaviour(
    "head-find-view",
    objective="Move the camera until it sees the hand from no more than 50° above: measure the view from two "
              "small hand moves; if too steep, move the camera back along its own image-down axis, tilt it up "
              "by the image shift that makes, look down at the hand again, and measure again.",
    params=(),
    assumptions=("the camera is carried by a robot that can move it (the RTX, §4.5)",
                 "the hand is empty and still above the part, its marker in view"),
    uses=("find-hand-marker", "hand-move", "head-rotate", "head-move", "head-look-down"),
    failures=("the view is still steeper than 50° after 6 moves",
              "the hand marker did not move in the picture when the hand moved"),
    requires=("hand-empty", "camera-sees-hand", "hand-above(part)"),
    ensures=("camera-aimed-at(part)", "camera-sees-hand"), breaks=("T-valid",),
    knows=("threshold: the steepest view, 50°", "height: 150 mm camera moves, 6 at most", "height: 20 mm probing moves"),
    senses=("camera",), coupling=("closed-loop", "each camera move of 150 mm", "the view is 50° down or less"),
    section="§4.4.3 (25-50°), §4.5, §4.7 (near the vertical the fingers are obscured)", family=FAMILY,
    level="ground",
    returns="the camera's elevation at the end (degrees, as measured)",
)
def head_find_view(ctx) -> float:
    """Why: the default cell's RTX stands where it stands; a part below it is seen from 70-85° above, the
    hand over it hides its top edge and head-look-down's pan turns the picture instead of moving it."""
    el = 90.0
    for k in range(VIEW_MOVES + 1):
        el, scale = view_of_hand(ctx)
        ctx.log(f"head-find-view: the camera looks about {el:.0f}° down at the hand ({scale:.2f} px/mm)")
        if el <= VIEW_STEEP:
            break
        if k == VIEW_MOVES:
            raise ModuleFailure("head-find-view", f"the view is still about {el:.0f}° down after {VIEW_MOVES} "
                                                  f"moves of {VIEW_STEP:.0f} mm")
        # image-down: for a camera looking steeply down, mostly away from the hand and a little down
        ctx.call("head-move", 0.0, VIEW_STEP, 0.0)
        # the hand moved up the picture by about the move times the scale at the hand: tilt back up by that
        ctx.call("head-rotate", 0.0, -VIEW_STEP * scale / PX_PER_DEG)
    for k in range(LOOK_TRIES_STEEP):
        try:
            ctx.call("head-look-down")
            break
        except ModuleFailure:
            if k == LOOK_TRIES_STEEP - 1:
                raise
    return el
