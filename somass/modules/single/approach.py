"""hand-approach: from 2h above the part to its top edge, servoing in the image (thesis §4.4.1, §7.3, figure 4-10).

The hand descends h (the image of a known vertical move gives the camera's
elevation, roughly), servoes to the approach point h above the edge's
midpoint (``hand-move-above``, which refines the map T), turns parallel to
the edge, descends to the near point and servoes to it; then it feels for
the top with the closed fingers, in case the camera's edge was another
cube's (figure 4-15's hidden edge).  The hand's size comes from the cell.
"""
from __future__ import annotations

import numpy as np

from somass.modules.single import servo as sv
from somass.modules.single.design import FAMILY, H, NEAR
from somass.modules.single.feel import STEP_IN, feel_across
from somass.modules.single.pictures import rig
from somass.modules.single.servoing import probe_along
from somass.modules.single.tracking import settle_tips
from somass.modules.single.views import PartView, ReachResult, Servo
from somass.registry import ModuleFailure, behaviour, param

MIN_ELEVATION = 12.0    #: degrees: a camera lower than this sees the approach plane nearly edge-on (§4.7)
#: The least sine of the elevation the first T is built with: the descent's image gives the elevation only
#: roughly (cos is flat near 0°), and a near-zero sine would make T nearly singular; the servo then refines
#: it (set with the colourless-pixel tracking, commit c99bb19).
MIN_ROUGH_SIN = 0.25
FEEL_IN = 10.0          #: mm further in before feeling across the face, so the fingers are well on it
PROBE = 20.0            #: mm along the line of sight the hand moves (and back) to check a low elevation


@behaviour(
    "hand-approach",
    objective="Move the hand close to the part's top edge: down h, servo to the approach point, rotate parallel "
              "to the edge, down near the part, servo to the near point.",
    params=(param("view", "value", doc="PartView from find-part: the top corner and its edges"),),
    assumptions=("the hand is 2h above the part's top", "the camera does not move", "the part's height is known"),
    uses=("hand-move-track", "hand-move-above", "hand-rotate-to-parallel", "hand-move-down-close", "hand-move",
          "hand-feel-parallel"),
    failures=("the camera is near the horizontal", "hand-move-above did not converge"),
    requires=("hand-empty", "hand-above(part)", "camera-aimed-at(part)"),
    ensures=("hand-near(part)", "T-valid"),
    knows=("height: h = 40 mm to the approach plane, the near point 10 mm above the top", "size: the hand's, from the cell",
           "size: the cube"),
    senses=("camera", "z-force", "arm-position"),
    coupling=("closed-loop", "each servo move (hand-move-above), each small rotation (hand-rotate-to-parallel)",
              "the fingertips' midpoint is at the near point in the image, then the far edge is felt"),
    section="§4.4.1, §7.3, figure 4-10, appendix A", family=FAMILY, level="ground",
    returns="ReachResult: the hand's final x, y, yaw and the grasped cube's centre",
)
def hand_approach(ctx, view: PartView) -> ReachResult:
    hand, gripper, _, _ = rig(ctx)
    shape = ctx.hand_shape
    servo = Servo(view.tips)
    top = float(hand.here().position[2]) - 2 * H           # head-follow-hand-to left the hand 2h above the top
    settle_tips(ctx, servo)
    down, yaw = _first_map(ctx, servo, gripper)
    edge, chose = _choose_edge(view, servo, yaw)
    a = edge.midpoint - down                       # the approach point: h above the edge's midpoint
    servo.first_moves = ctx.call("hand-move-above", a, servo)
    elevation = _elevation(ctx, servo, yaw)
    ctx.call("hand-rotate-to-parallel", edge, servo)
    _to_near_point(ctx, servo, edge)
    # The servo put the centre of the fingertips' *visible* faces over the edge's midpoint; the tool
    # point is behind it, as seen from the camera (the hand's own geometry).  The grasped cube's
    # centre is then half a cube inward from the edge: the side the camera is on.
    here = hand.here()
    ax, ay = sv.hand_axes(here.yaw)
    toward = sv.plane_direction(servo.T, np.array([0.0, 1.0]))        # image-down: towards the camera
    edge_mid = np.asarray(here.position[:2]) + sv.visible_tip_offset(toward, ax, ay, shape.finger_width,
                                                                            shape.finger_thickness)
    inward = ax if float((servo.T @ ax)[1]) > 0 else -ax
    # feel for the top: was the camera's edge the grasped cube's? (a cube behind it can hide it)
    landing = ctx.call("hand-move-down-close", top, inward)
    if landing.sideways:
        edge_mid = _found_along(ctx, top, inward, ay)
    elif landing.stepped > 0:
        edge_mid = _feel_for_the_face(ctx, top, inward, ay)
    # and feel where the far edge is, and which way it runs: the camera put it within a few mm, mostly along
    # its line of sight, and the hand parallel to the edge the camera chose, which may not be the face's
    edge_mid, _turned = ctx.call("hand-feel-parallel", top, -inward, edge_mid)
    yaw = float(hand.here().yaw)
    ax = sv.hand_axes(yaw)[0]
    inward = ax if float(ax @ inward) > 0 else -ax
    back = edge_mid - np.asarray(hand.here().position[:2])
    ctx.call("hand-move", float(back[0]), float(back[1]), 0.0)
    hand.wait()
    cx, cy = edge_mid + 0.5 * ctx.cube * inward
    return ReachResult(float(cx), float(cy), yaw, servo.moves, servo.first_moves, servo.moves_to_2mm,
                       servo.rotations, servo.recoveries, elevation, chose)


def _first_map(ctx, servo: Servo, gripper) -> tuple[np.ndarray, float]:
    """Down h, watching: T₁ from the fingertip vector and the descent's image (§4.4.1, hand-move-down-half).

    Returns the image of the descent (pixels) and the hand's yaw.  The descent gives the elevation only
    roughly (cos is flat near 0°); the servo refines it.
    """
    m0 = servo.tips.mid
    ctx.call("hand-move-track", (0.0, 0.0, -H), servo)
    down = servo.tips.mid - m0
    span = gripper.width + ctx.hand_shape.finger_thickness   # the fingertip centres' distance, mm
    view_el = sv.elevation(servo.tips.vector, span, down, H)
    rough = sv.Elevation(view_el.scale, max(view_el.sin, MIN_ROUGH_SIN), view_el.cos)
    yaw = ctx.hand().here().yaw
    servo.T = sv.first_estimate(servo.tips.vector, span, rough, yaw)
    return down, yaw


def _choose_edge(view: PartView, servo: Servo, yaw: float):
    """The top edge to approach, chosen again through T: the ±40° extension (figure 4-15).

    The edge whose direction in the approach plane is nearest the hand's y axis, as hand-face-camera left
    it, so that the hand stays nearly head-on to the camera while it turns parallel (a cube's top face is
    square: reach reports the yaw modulo a quarter turn).  Choosing by the part's nominal yaw instead turned
    the hand back up to 90° from head-on and lost a fingertip behind the other (default cell, b1).
    Returns the edge and which rule chose it ("fingertips": find-part's, "map": the other one).
    """
    edge, chose = view.edge, "fingertips"
    if view.other is not None:
        ay = sv.hand_axes(yaw)[1]
        ta = abs(sv.line_angle(ay, sv.plane_direction(servo.T, view.edge.vector)))
        tb = abs(sv.line_angle(ay, sv.plane_direction(servo.T, view.other.vector)))
        if tb < ta:
            edge, chose = view.other, "map"
    return edge, chose


def _elevation(ctx, servo: Servo, yaw: float) -> float:
    """The camera's elevation (degrees) from the refined T: the foreshortening of the hand's x against its y.

    Fails when the camera is so low that the approach plane is seen edge-on (§4.4.3, §4.7), but only once T
    has seen a move along the line of sight: the servo's moves may all have gone across it, leaving T's
    x column the descent's rough guess (on the reach cell it read 20° for a camera 30° down, seed 0's b7, and
    the issue's failure 'about 10° down' was on that cell, whose camera looks 27-31° down).
    """
    elevation = sv.plane_elevation(servo.T, yaw)
    if elevation < MIN_ELEVATION:
        probe_along(ctx, servo, PROBE * sv.hand_axes(yaw)[0])
        elevation = sv.plane_elevation(servo.T, yaw)
    if elevation < MIN_ELEVATION:
        raise ModuleFailure("hand-approach", f"the camera is near the horizontal (about {elevation:.0f}° down): "
                                             "the approach plane is seen edge-on (§4.7)")
    return elevation


def _to_near_point(ctx, servo: Servo, edge) -> None:
    """Down close to the near point, then servo to it (§7.3).

    The edge's midpoint again, now that T is known: half a cube along the edge from the top corner (the
    outline's most reliable point), rather than halfway to a far corner that noise or a neighbour can move.
    """
    m1 = servo.tips.mid
    ctx.call("hand-move-track", (0.0, 0.0, -(H - NEAR)), servo)
    down2 = servo.tips.mid - m1
    along = sv.plane_direction(servo.T, edge.vector)
    mid_px = np.asarray(edge.start, float) + servo.T @ (0.5 * ctx.cube * along)
    b = mid_px - down2 * (NEAR / (H - NEAR))
    ctx.call("hand-move-above", b, servo)
    # Parallel again, now that the fingertips are next to the edge in the picture: "parallel lines project to
    # parallel image lines" only under an affine view (§4.4.2), and 30 mm higher and a few cm off, the
    # perspective turns the image of the same direction by a degree or two, which a low view multiplies
    # several times in the plane (reach-accuracy seed 3, trial 1: 9° off, 5° after this).
    ctx.call("hand-rotate-to-parallel", edge, servo)
    ctx.call("hand-move-above", b, servo)


def _feel_for_the_face(ctx, top: float, inward: np.ndarray, ay: np.ndarray) -> np.ndarray:
    """Where the top face's edge really is, felt for when the camera's edge was another cube's (figure 4-15).

    The closed fingers' leading side met the top face's far edge within the last step.  The edge the
    camera took was another cube's, so its middle does not say where the face is sideways either: feel
    across the face for its sides.  Returns the edge's middle (mm, base frame), the hand above it.
    """
    hand = ctx.hand()
    probe = np.asarray(hand.here().position[:2])
    edge_mid = probe + (ctx.hand_shape.finger_width / 2.0 - STEP_IN / 2.0) * inward
    ctx.call("hand-move", *(float(v) for v in (FEEL_IN * inward)), 0.0)
    hand.wait()
    side = feel_across(ctx, top, ay)
    if side is not None:
        edge_mid = edge_mid + side * ay
    back = edge_mid - np.asarray(hand.here().position[:2])
    ctx.call("hand-move", float(back[0]), float(back[1]), 0.0)
    hand.wait()
    return edge_mid


def _found_along(ctx, top: float, inward: np.ndarray, ay: np.ndarray) -> np.ndarray:
    """Where to look for the far edge when hand-move-down-close found the face along the camera's edge.

    The closed fingers' footprint (the finger width across the edge) met the face somewhere: its far edge
    is within a cube and a half beyond the hand, which hand-feel-parallel's search covers from half a cube
    beyond it.  Sideways, the face's middle is felt from where the fingers landed.
    """
    hand = ctx.hand()
    probe = np.asarray(hand.here().position[:2])
    side = feel_across(ctx, top, ay)
    return probe - 0.5 * ctx.cube * inward + (0.0 if side is None else side) * ay
