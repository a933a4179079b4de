"""The camera head following the hand (thesis §4.5, §7.3, figures 7-1 and 7-2, appendix A).

The RTX carries the camera.  It keeps what moves (the hand) in the middle of
the view while the hand moves (``head-follow``), then looks down at the part
under the hand (``head-look-down``): look-and-move in image coordinates with
an empirical gain, no calibration (§4.2).
"""
from __future__ import annotations

import numpy as np

from somass.geometry import Transform
from somass.modules.single.design import FAMILY, H, PX_PER_DEG
from somass.modules.single.pictures import grey_frame, rig, size
from somass.registry import ModuleFailure, behaviour, param

FOLLOW_DT = 0.8         #: s between the two pictures head-follow differences (the thesis's ~2 Hz full frames, §8.7)
FOLLOW_WAIT = 4.0       #: s head-follow waits for the hand to show moving before it gives up
MIN_MOTION = 40         #: changed pixels that count as the hand having moved
MOTION_LEVEL = 30       #: grey levels of difference that count as motion (find-moving's own default)
MOTION_MIN_AREA = 8     #: pixels: the smallest moving blob head-follow considers (a far hand moves little)
FOLLOW_REF_Y = 0.35     #: head-follow keeps the moving hand this far down the view (a share of its height)
LOOK_REF_Y = 0.06       #: head-look-down puts the marker this far down the view, so the part below is central
LOOK_TOL = 0.04         #: head-look-down is done when the marker is this share of the width from its place
LOOK_TRIES = 8          #: head-look-down gives up after this many moves
HEAD_GAIN = 0.8         #: the share of the image error each look-and-move corrects (damped: PX_PER_DEG is rough)


def rotate_towards(ctx, error: np.ndarray, gain: float = HEAD_GAIN) -> None:
    """Pan and tilt to move what is at *error* (pixels from the reference) to the reference (figure 7-1)."""
    ctx.call("head-rotate", gain * float(error[0]) / PX_PER_DEG, gain * float(error[1]) / PX_PER_DEG)


@behaviour(
    "head-follow",
    objective="Pan and tilt the camera to keep what moves (the hand) at the centre of the view while the hand moves.",
    params=(),
    assumptions=("the hand is in view and moving", "nothing else moves",
                 "the hand does not move too fast to track (10 mm/s)"),
    uses=("find-moving", "head-rotate"),
    failures=("lost the moving hand",),
    requires=("camera-sees-hand",), ensures=("camera-sees-hand",), breaks=("T-valid",),
    knows=("gain: the head's empirical pixels per degree of pan and tilt (§7.3)",),
    senses=("camera",), coupling=("closed-loop", "each frame (look and move, proportional)", "the hand stops moving"),
    section="§4.5, §7.3, figure 7-1", family=FAMILY, level="ground",
)
def head_follow(ctx) -> int:
    hand, _, _, cam = rig(ctx)
    w, h = size(cam)
    ref = np.array([(w - 1) / 2.0, FOLLOW_REF_Y * (h - 1)])
    clock = ctx.cell.clock
    steps = 0
    while hand.moving:
        a = grey_frame(cam)
        waited = 0.0
        mot = None
        # a far camera sees a slow hand move little: wait longer for the second picture until it shows
        while hand.moving and waited < FOLLOW_WAIT:
            clock.sleep(FOLLOW_DT)
            waited += FOLLOW_DT
            mot = ctx.call("find-moving", a, grey_frame(cam), None, MOTION_LEVEL, MOTION_MIN_AREA)
            if mot is not None and mot.area >= MIN_MOTION:
                break
        if mot is None or mot.area < MIN_MOTION:
            if hand.moving:
                raise ModuleFailure("head-follow", f"lost the moving hand (nothing moved in {FOLLOW_WAIT:.0f} s)")
            break
        rotate_towards(ctx, np.asarray(mot.centroid) - ref)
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
    requires=("camera-sees-hand",), ensures=("camera-aimed-at(part)", "camera-sees-hand"), breaks=("T-valid",),
    knows=("location: the reference point high in the view (figure 7-2)", "gain: pixels per degree of pan and tilt"),
    senses=("camera",), coupling=("closed-loop", "each frame (look and move)", "the marker is at the reference point"),
    section="§4.5, §7.3, figure 7-2", family=FAMILY, level="ground",
)
def head_look_down(ctx) -> np.ndarray:
    _, _, _, cam = rig(ctx)
    w, h = size(cam)
    loc = np.array([(w - 1) / 2.0, LOOK_REF_Y * (h - 1)])
    for _ in range(LOOK_TRIES):
        x = ctx.call("find-hand-marker")
        err = x - loc
        if float(np.hypot(*err)) < LOOK_TOL * w:
            return x
        rotate_towards(ctx, err)
    raise ModuleFailure("head-look-down", f"the hand marker did not settle at the reference point in {LOOK_TRIES} moves")


@behaviour(
    "head-follow-hand-to",
    objective="Move the hand to above p while the camera follows it, then aim the camera at the part below the hand.",
    params=(param("p", "transform", "in", "the part's nominal location"),),
    assumptions=("the camera sees the hand at the start (meeting)",),
    uses=("find-hand-marker", "hand-move-to", "head-follow", "head-look-down", "head-find-view", "hand-face-camera"),
    failures=("lost the moving hand", "no hand marker in view", "head-find-view: the view is still too steep"),
    requires=("camera-sees-hand",),
    ensures=("hand-above(p)", "camera-aimed-at(p)", "camera-sees-hand"), breaks=("T-valid",),
    knows=("location: p, the part's nominal location", "height: the hand stops 2h above the part's top",
           "speed: 10 mm/s, slow enough for head-follow"),
    senses=("camera",),
    coupling=("closed-loop", "each frame while the hand moves (head-follow), then head-look-down's look-and-move",
              "the hand stops and the marker is at head-look-down's reference point"),
    section="§4.5, §7.3, appendix A", family=FAMILY,
)
def head_follow_hand_to(ctx, p: Transform) -> None:
    hand, _, _, _ = rig(ctx)
    ctx.call("find-hand-marker")
    x, y, z = p.position
    ctx.call("hand-move-to", Transform.xyz_rz(x, y, z + 2 * H, p.yaw))
    ctx.call("head-follow")
    hand.wait()
    try:
        ctx.call("head-look-down")
    except ModuleFailure:
        # From nearly overhead, pan turns the picture about its middle instead of moving the marker across
        # it, so the marker may not settle; head-find-view centres it by itself, lowers the view and looks
        # down again (and fails by name if it cannot).
        pass
    ctx.call("head-find-view")        # ours: a camera over the hand moves back to a view of 50° or less
    ctx.call("hand-face-camera")      # ours: the RTX stays put, so far to the side the fingers are seen obliquely
