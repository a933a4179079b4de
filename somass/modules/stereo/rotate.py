"""Turning the fingers parallel to a block on one camera (thesis §5.3.2, §7.4: "choose one camera and get a block edge").

Chapter 4's ``hand-rotate-to-parallel`` turns the camera it looks through
(it asks for a carried camera, ``ctx.carried_camera()``), and chapter 5's
cameras stand still, so it fails by name on the stereo cell; this is the
same strategy on a fixed camera.  The camera chosen is the one that sees a
top edge of the block longest (the most nearly square-on).  The fingertip
line and the edge are both mapped into the horizontal motor plane (m1, m2)
by the inverse of the camera's 2×2 part of the calibration: a linear map
keeps parallel lines parallel, so they are parallel there exactly when they
are parallel on the table, whatever the map's skew.  The hand turns by the
angle between them until it is under :data:`PARALLEL_TOL`; the first turn
also tells which way the wrist turns the angle (the map may mirror).
"""
from __future__ import annotations

import math

import numpy as np

from somass.modules.stereo.design import CAMERAS, FAMILY
from somass.modules.stereo.devices import motor_arm
from somass.modules.stereo.seeing import nearest, outline, top_edges, wood_blobs
from somass.modules.stereo.views import BlockHandle, StereoServo
from somass.registry import ModuleFailure, behaviour, param

PARALLEL_TOL = 1.5      #: degrees in the motor plane: parallel enough (the thesis's 5° of orientation, §5.5)
MAX_ROTATIONS = 6
MATCH_RADIUS = 25.0     #: pixels, as find-block-stereo's
MIN_SPAN = 8.0          #: pixels: a fingertip line shorter than this in a camera is too short to measure


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    """The signed angle (degrees) from line *a* to line *b*, in (-90, 90]."""
    d = math.degrees(math.atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1]))
    return (d + 90.0) % 180.0 - 90.0


def block_edges(ctx, block: BlockHandle, servo: StereoServo) -> list[np.ndarray]:
    """The top edges of *block* seen in both cameras, each mapped into the horizontal motor plane."""
    out = []
    for cam in CAMERAS:
        frame = ctx.camera(cam).grab(colour=True)
        blob = nearest(wood_blobs(frame), block.seen[cam], MATCH_RADIUS)
        if blob is None:
            continue
        A_inv = np.linalg.inv(servo.cal.plane(cam))
        out.extend(A_inv @ (b - a) for a, b in top_edges(outline(frame, blob), blob.centroid)[:2])
    if not out:
        raise ModuleFailure("hand-rotate-to-parallel-fixed", f"no top edge of block {block.index} in either camera")
    return out


def tip_line(servo: StereoServo, keep: str | None = None) -> tuple[str, np.ndarray]:
    """(camera, the fingertip line in the motor plane) from camera *keep* while it sees the line, else from the
    camera that sees the tips farthest apart (the two cameras' perspective differs by a degree or two)."""
    spans = {c: float(np.linalg.norm(servo.hand.tips[c].vector)) for c in CAMERAS}
    cam = keep if keep is not None and spans[keep] >= 2 * MIN_SPAN else max(CAMERAS, key=spans.get)
    if float(np.linalg.norm(servo.hand.tips[cam].vector)) < MIN_SPAN:
        raise ModuleFailure("hand-rotate-to-parallel-fixed", "the fingertips are seen edge-on in both cameras")
    return cam, np.linalg.inv(servo.cal.plane(cam)) @ servo.hand.tips[cam].vector


@behaviour(
    "hand-rotate-to-parallel-fixed",
    objective="Rotate the hand until its fingertip line is parallel to a top edge of the block, comparing "
              "them in the horizontal motor plane, on the fixed camera that sees the fingertips best.",
    params=(param("p", "value", doc="BlockHandle: the block"), param("servo", "value", doc="StereoServo (J, hand)")),
    assumptions=("the hand is above the block, fingers open", "the wrist turns the hand about the vertical",
                 "J is valid", "the cameras do not move"),
    uses=("locate-hand-stereo", "hand-rotate"),
    failures=("no top edge of the block seen", "not parallel after 6 rotations"),
    requires=("J-valid", "camera-sees-hand", "hand-empty"),
    knows=("threshold: parallel within 1.5°",), senses=("camera",),
    coupling=("closed-loop", "each rotation", "the fingertip line is parallel to the edge"),
    section="§4.4.2, §5.3.2, §7.4", family=FAMILY, level="ground",
    returns="the rotation made in all (degrees)",
)
def hand_rotate_to_parallel_fixed(ctx, p: BlockHandle, servo: StereoServo) -> float:
    arm = motor_arm(ctx, "hand-rotate-to-parallel-fixed")
    edges = block_edges(ctx, p, servo)
    servo.hand = ctx.call("locate-hand-stereo", servo.hand, None)
    cam, t = tip_line(servo)
    e = min(edges, key=lambda x: abs(_angle(t, x)))     # the edge needing the least turn
    total, gain = 0.0, 1.0
    last = None
    for _ in range(MAX_ROTATIONS + 1):
        cam, t = tip_line(servo, cam)
        d = _angle(t, e)
        if last is not None and abs(last[1]) > 2.0:
            ratio = (last[0] - d) / last[1]     # the turn seen per degree commanded: negative if the map mirrors
            if 0.1 <= abs(ratio) <= 5.0:     # the motor plane is skewed: its angles run up to a few times slower
                gain = ratio
        if abs(d) < PARALLEL_TOL:
            return total
        if servo.rotations >= MAX_ROTATIONS:
            break
        cmd = d / gain
        ctx.call("hand-rotate", cmd)
        arm.wait()
        last = (d, cmd)
        servo.rotations += 1
        total += cmd
        servo.hand = ctx.call("locate-hand-stereo", servo.hand, None)
    raise ModuleFailure("hand-rotate-to-parallel-fixed", f"not parallel to the edge after {MAX_ROTATIONS} rotations "
                                                         f"({d:.1f}° in the {cam} camera)")
