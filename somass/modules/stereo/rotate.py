"""Turning the fingers parallel to a block on one camera (thesis §5.3.2, §7.4: "choose one camera and get a block edge").

Chapter 4's ``hand-rotate-to-parallel`` turns the camera it looks through
(it asks for a carried camera, ``ctx.carried_camera()``), and chapter 5's
cameras stand still, so it fails by name on the stereo cell; this is the
same task on a fixed camera.  Seen from 20° above, horizontal directions are
foreshortened threefold in depth, so angles in the image are not angles on
the table.  The wrist's own turn is the yardstick: the fingertip line is
seen at its start and after a known turn α of the wrist (the hand turns
with the wrist about the vertical, degree for degree), which gives the
linear map M from the table's directions, measured from the fingertip line
at the start, to the image: t(θ) = M (cos θ, sin θ).  The block's longest
top edge e (the one most nearly square to its camera, best measured), taken
through M⁻¹, is then an angle on the table, and the hand turns to be parallel
to it or to the face across it (a cube: either grasps), whichever is nearer;
one more look corrects what is left.  The camera is the one that sees that
edge; the fingertips must show as a line in it.
"""
from __future__ import annotations

import math

import numpy as np

from somass.modules.stereo.design import CAMERAS, FAMILY
from somass.modules.stereo.devices import motor_arm
from somass.modules.stereo.seeing import nearest, outline, top_edges, wood_blobs
from somass.modules.stereo.views import BlockHandle, StereoServo
from somass.registry import ModuleFailure, behaviour, param

PROBE = 30.0            #: degrees: the wrist's known turn that measures the map (small enough to keep the tips apart)
PARALLEL_TOL = 2.0      #: degrees on the table: parallel enough (the thesis's 5° of orientation, §5.5)
MAX_CORRECTIONS = 4
MATCH_RADIUS = 25.0     #: pixels, as find-block-stereo's
MIN_SPAN = 8.0          #: pixels: a fingertip line shorter than this in a camera is too short to measure


def _wrap90(a: float) -> float:
    """*a* degrees reduced to (-45, 45]: a cube's faces repeat every 90°."""
    return -((-a + 45.0) % 90.0 - 45.0)


def block_edges(ctx, block: BlockHandle) -> list[tuple[str, np.ndarray]]:
    """(camera, image vector) of the longest top edge of *block* in each camera, longest first.

    The longest is the one most nearly square to its camera's line of sight; an edge running away from
    the camera is foreshortened, and its direction, a few pixels long, is a poor measure.
    """
    out = []
    for cam in CAMERAS:
        frame = ctx.camera(cam).grab(colour=True)
        blob = nearest(wood_blobs(frame), block.seen[cam], MATCH_RADIUS)
        if blob is None:
            continue
        edges = top_edges(outline(frame, blob), blob.centroid)
        if edges:
            out.append((cam, edges[0][1] - edges[0][0]))
    if not out:
        raise ModuleFailure("hand-rotate-to-parallel-fixed", f"no top edge of block {block.index} in either camera")
    return sorted(out, key=lambda ce: -float(np.hypot(*ce[1])))


def _tips(ctx, servo: StereoServo, cam: str, like=None) -> np.ndarray | None:
    """The fingertip line in *cam*, in the sense of *like*; None when the tips are edge-on there."""
    servo.hand = ctx.call("locate-hand-stereo", servo.hand, None)
    t = servo.hand.tips[cam].vector
    if float(np.linalg.norm(t)) < MIN_SPAN:
        return None
    return -t if like is not None and float(t @ like) < 0 else t     # a line: keep the sense of the last look


def _table_angle(M_inv: np.ndarray, v: np.ndarray) -> float:
    w = M_inv @ v
    return math.degrees(math.atan2(w[1], w[0]))


@behaviour(
    "hand-rotate-to-parallel-fixed",
    objective="Rotate the hand until its fingertip line is parallel to a face of the block, on the fixed camera "
              "that sees a top edge best, measuring angles on the table by a known turn of the wrist.",
    params=(param("p", "value", doc="BlockHandle: the block"), param("servo", "value", doc="StereoServo (J, hand)")),
    assumptions=("the hand is above the block, fingers open", "the wrist turns the hand about the vertical, "
                 "degree for degree", "the cameras do not move", "the block is a cube"),
    uses=("locate-hand-stereo", "hand-rotate"),
    failures=("no top edge of the block seen", "the fingertips edge-on in the chosen camera",
              "not parallel after 4 corrections"),
    requires=("camera-sees-hand", "hand-empty"),
    knows=("threshold: parallel within 2°", "size: the probing turn, 30°"), senses=("camera",),
    coupling=("closed-loop", "each rotation", "the fingertip line is parallel to a face"),
    section="§4.4.2, §5.3.2, §7.4", family=FAMILY, level="ground",
    returns="the rotation made in all (degrees)",
)
def hand_rotate_to_parallel_fixed(ctx, p: BlockHandle, servo: StereoServo) -> float:
    arm = motor_arm(ctx, "hand-rotate-to-parallel-fixed")
    edges = block_edges(ctx, p)
    servo.hand = ctx.call("locate-hand-stereo", servo.hand, None)
    spans = {c: float(np.linalg.norm(servo.hand.tips[c].vector)) for c in CAMERAS}
    usable = [ce for ce in edges if spans[ce[0]] >= 2 * MIN_SPAN]
    if not usable:
        raise ModuleFailure("hand-rotate-to-parallel-fixed", "the fingertips are seen edge-on in every camera "
                                                             "that sees a top edge of the block")
    cam, edge = usable[0]
    seen = [(0.0, _tips(ctx, servo, cam))]
    theta = total = 0.0
    for probe in (PROBE, -2.0 * PROBE):     # the other way if the first turn shows the tips edge-on
        ctx.call("hand-rotate", probe)
        arm.wait()
        servo.rotations += 1
        theta += probe
        total += probe
        t = _tips(ctx, servo, cam, seen[-1][1])
        if t is not None:
            seen.append((theta, t))
            break
    else:
        raise ModuleFailure("hand-rotate-to-parallel-fixed", f"the fingertips go edge-on in the {cam} camera "
                                                             f"either way the wrist turns")
    for _ in range(MAX_CORRECTIONS + 1):
        # t(θ) = M (cos θ, sin θ) over every look so far, least squares: the later looks refine M
        C = np.array([[math.cos(math.radians(a)), math.sin(math.radians(a))] for a, _ in seen])
        T = np.array([t for _, t in seen])
        M = np.linalg.lstsq(C, T, rcond=None)[0].T
        if abs(np.linalg.det(M)) < 1e-6 * float(T[0] @ T[0]):
            raise ModuleFailure("hand-rotate-to-parallel-fixed", "the probing turn did not show in the image")
        M_inv = np.linalg.inv(M)
        d = _wrap90(_table_angle(M_inv, edge) - theta)
        if abs(d) < PARALLEL_TOL:
            return total
        ctx.call("hand-rotate", d)
        arm.wait()
        servo.rotations += 1
        theta += d
        total += d
        # the line's sense from where M says it went, not from the last look: a turn of 40° on the table can
        # turn the line's image by more than 90° where depth is foreshortened threefold, and the sense taken from
        # the last look then flips and spoils M (stereo-cell seed 109: not parallel after 4 corrections)
        t = _tips(ctx, servo, cam, M @ np.array([math.cos(math.radians(theta)), math.sin(math.radians(theta))]))
        if t is None:
            return total        # parallel to an edge square to this camera's view hides a tip: the turn stands
        seen.append((theta, t))
    raise ModuleFailure("hand-rotate-to-parallel-fixed", f"not parallel after {MAX_CORRECTIONS} corrections "
                                                         f"({d:.1f}° in the {cam} camera)")
