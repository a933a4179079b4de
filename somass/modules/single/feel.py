"""Feeling for the part's top with the closed fingers (thesis §4.4.1's hand-move-down-close; figure 4-15).

Beyond the thesis: a cube lying behind the handle can look like the top edge
in the picture, and no silhouette tells the two apart; the hand can, because
its z axis stops on whatever the closed fingers meet (force limited, docs/architecture.md §5).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from somass.modules.single import servo as sv
from somass.modules.single.design import FAMILY, PROBE_CLEAR, PROBE_STEP
from somass.modules.single.pictures import rig
from somass.registry import ModuleFailure, behaviour, param

#: mm below the top the fingers may go looking for it: past TOUCH_TOL, so a touch off the face reads as one
PROBE_DEPTH = 8.0
FEEL_TRAVEL = 40.0      #: mm/s: the hand's moves between touches, the fingers above the top (nothing watches them)
TOUCH_TOL = 5.0         #: mm: a touch this close to the top's height is the top
MAX_STEP_IN = 72.0      #: mm: the furthest hand-move-down-close steps towards the camera
#: mm: the furthest hand-move-down-close looks along the camera's edge, each way: the ell's top cube is up to
#: two cubes along from the lower cube whose edge the camera may have taken, plus the hand's place on it
ALONG_REACH = 75.0
#: mm per step of hand-move-down-close towards the camera: the closed fingers stay on the top face over a
#: cube plus their width, so half a cube cannot step over it, and hand-feel-edge finds the edge within the
#: last step (its search reaches EDGE_SEARCH either side of the step's middle)
STEP_IN = 15.0
FEEL_REACH = 2.0        #: cubes: the furthest feel-across steps each way before it stops looking for the face's side
#: mm either side of the camera's far edge that hand-feel-edge looks for it: reach's worst position error on
#: the §4.7 set-up is 3.2 mm and on the chair's 5.3 mm (seeds 0-59 of both cells, before this module)
EDGE_SEARCH = 8.0
#: mm: the furthest from the camera's edge that hand-feel-edge looks, a search width at a time; further, the
#: camera's edge was not this face's (a location a cube off is a named failure, not an answer)
EDGE_REACH = 24.0
EDGE_RES = 0.5          #: mm: hand-feel-edge halves the interval until it is this short (the gaps are 2 mm)
#: mm either side of the hand's middle, along its y axis, that hand-feel-parallel feels the far edge.  A
#: touch reads the edge's furthest point under the closed fingers' footprint (the finger thickness either
#: side, 8 mm), so the two footprints must not overlap (at 6 mm both read a corner between them: default
#: seed 1's fork2, 36° off, read as parallel); at 9 mm they reach 17 mm from the middle, past the 30 mm
#: face's side, so a turned edge is felt again from the face's middle
SIDE = 9.0
SIDE_SEARCH = 4.0       #: mm either side of the first touch's edge that the second is looked for at first
SIDE_RES = 0.25         #: mm: each side's edge to this, so the felt direction is good to about 0.8°
#: degrees: a hand turned less than this from the felt edge is left; more, and it turns by what it felt (the
#: thesis's reach was within 5.3°, figure 4-14; zpick's single snap squares a part the hand is turned from
#: about its jaw contact, which moves it along the hand's x: seed 7's zed, 20° off, was put 3.7 mm out).
#: 3° let a test's hand stop 3.8° off (the footprint past the face's side reads the edge short)
PARALLEL_TOL = 2.0
TURNS = 6               #: hand-feel-parallel turns at most this many times (each takes 60-90 % of the error)
#: mm either side of the grasped cube's side, as the camera placed it, that hand-feel-parallel looks for the
#: face's end along the edge: past reach's worst position error on the §4.7 set-up, 3.2 mm (EDGE_SEARCH's
#: figure); further off, the face's sides are felt coarsely first (PROBE_STEP steps)
ALONG_SEARCH = 4.0
#: mm: the camera's place along the edge is kept while the felt end puts the cube within this of it (the
#: bisection's resolution, EDGE_RES); further, the touch's place is taken.  zpick may grasp across the other
#: axis, and its single snap then keeps an error along this edge (bathtub diagnosis seeds 13, 45: the zed
#: 1.5-2.2 mm off along it, and the next part, put 2 mm from it, landed on its cube)
ALONG_TOL = EDGE_RES
#: mm: the face's sides felt in PROBE_STEP steps are each within half a step, so a row of cubes felt along a
#: parallel hand's y is a whole number of cubes long within a step; half a step more for the footprint's
#: corner when the hand is up to PARALLEL_TOL off.  Further from it, the hand is not parallel (NotARow)
ROW_TOL = 1.5 * PROBE_STEP


def _move(ctx, dx: float, dy: float, dz: float) -> None:
    """A move between touches, the fingers clear of the top: at FEEL_TRAVEL, and waits.  The descents that
    feel (touch) stay at reach's speed."""
    hand = ctx.hand()
    speed = hand.speed
    if dz >= 0.0:
        hand.speed = max(speed, FEEL_TRAVEL)        # across or up; down stays slow: it may meet something
    try:
        ctx.call("hand-move", float(dx), float(dy), float(dz))
        hand.wait()
    finally:
        hand.speed = speed


def touch(ctx, top: float) -> float:
    """Lower the closed fingers from just above *top* until they meet something; the tool point's height then."""
    hand = ctx.hand()
    ctx.call("hand-move", 0.0, 0.0, -(hand.here().position[2] - (top + ctx.hand_shape.tip_length / 2.0 - PROBE_DEPTH)))
    hand.wait()
    return float(hand.here().position[2])


@dataclass(frozen=True)
class Landing:
    """Where hand-move-down-close found the top face, from where it started (mm, base frame)."""

    stepped: float          #: towards the camera (the hidden edge, figure 4-15)
    sideways: float         #: along the camera's edge, when stepping towards the camera did not find it


@behaviour(
    "hand-move-down-close",
    objective="Feel for the part's top with the closed fingers (the z axis is force limited): confirm that the "
              "hand is over the grasped cube's top face, or step towards the camera until it is, or else "
              "look along the edge the camera saw.",
    params=(param("top", "value", doc="the height of the part's top face (mm), from the plan's location"),
            param("inward", "value", doc="unit approach-plane direction towards the camera (base frame)")),
    assumptions=("the hand is empty, a few mm above the top edge the camera chose",
                 "the topmost cube is the grasped one (SOMASS presents parts so, §4.6)"),
    uses=("hand-move",),
    failures=("touched something well above the part's top", "no top face within reach towards the camera "
              "or along the edge"),
    requires=("hand-empty",),
    knows=("height: the fingertips start 3 mm above the top", "height: 15 mm steps towards the camera",
           "size: 15 mm steps along the edge, up to 75 mm each way"),
    senses=("z-force",), coupling=("closed-loop", "each 15 mm step", "the closed fingers rest on the top face"),
    section="§4.4.1 (hand-move-down-close), beyond the thesis: figure 4-15's hidden edge", family=FAMILY,
    level="ground",
    returns="Landing: mm the hand moved towards the camera and along the edge to find the top face (0, 0 when "
            "the camera's edge was right)",
)
def hand_move_down_close(ctx, top: float, inward: np.ndarray) -> Landing:
    """Why: a cube lying *behind* the handle can rise above its far edge in the picture (a steep view of
    the ell); its edge then looks like the top edge, and no silhouette can tell the two apart.  The hand
    can: its z axis stops on whatever the closed fingers meet (docs/architecture.md §5).

    Seen end-on, the ell's lower cubes can make the whole top of the outline (default cell seeds 1, 2 and
    5, b2, in every figure: /work/notes/findings.md): the camera's edge is then a lower cube's, up to two
    cubes along the edge from the top one, and stepping towards the camera runs off the part's side.  So
    it then looks along the edge, both ways, on the line it started from and a step in."""
    hand, gripper, _, _ = rig(ctx)
    tip_length = ctx.hand_shape.tip_length
    level = top + tip_length / 2.0
    hand.wait()
    gripper.close()
    gripper.wait()
    start = hand.here()
    above = level + PROBE_CLEAR
    _move(ctx, 0.0, 0.0, above - start.position[2])
    hand.wait()
    stepped = 0.0
    try:
        while True:
            z = touch(ctx, top)
            if z > level + TOUCH_TOL:
                raise ModuleFailure("hand-move-down-close", f"touched something {z - level:.0f} mm "
                                                            "above the part's top")
            if z > level - TOUCH_TOL:
                return Landing(stepped, 0.0)
            if stepped >= MAX_STEP_IN:
                break
            _move(ctx, 0.0, 0.0, above - z)
            hand.wait()
            _move(ctx, float(inward[0]) * STEP_IN, float(inward[1]) * STEP_IN, 0.0)
            hand.wait()
            stepped += STEP_IN
        along = np.array([-float(inward[1]), float(inward[0])])
        origin = np.asarray(start.position[:2], float)
        for k in range(1, int(ALONG_REACH / STEP_IN) + 1):
            for side in (1.0, -1.0):
                for step_in in (0.0, STEP_IN):
                    goal = origin + side * k * STEP_IN * along + step_in * np.asarray(inward, float)
                    _move(ctx, 0.0, 0.0, above - hand.here().position[2])
                    hand.wait()
                    d = goal - np.asarray(hand.here().position[:2])
                    _move(ctx, float(d[0]), float(d[1]), 0.0)
                    hand.wait()
                    z = touch(ctx, top)
                    if abs(z - level) < TOUCH_TOL:
                        return Landing(step_in, side * k * STEP_IN)
        raise ModuleFailure("hand-move-down-close", f"no top face within {MAX_STEP_IN:.0f} mm towards the camera "
                                                    f"or {ALONG_REACH:.0f} mm along the edge")
    finally:
        _move(ctx, 0.0, 0.0, above - hand.here().position[2])
        hand.wait()
        gripper.open()
        gripper.wait()


def feel_across(ctx, top: float, across: np.ndarray) -> float | None:
    """With the closed fingers over the top face, step each way along *across* until they come off it.

    Returns how far the face's middle is from the start along *across* (mm), or None if the fingers
    were not on the face to begin with.
    """
    sides = feel_sides(ctx, top, across)
    return None if sides is None else 0.5 * (sides[0] + sides[1])


def feel_sides(ctx, top: float, across: np.ndarray) -> tuple[float, float] | None:
    """The top face's two sides along *across* (mm from the start, the − one first), felt as in feel_across.

    The closed fingertips' footprint is the finger thickness either side: they come off the face when the
    footprint's inner side has passed its side.  None if the fingers were not on the face to begin with.
    """
    hand, gripper, _, _ = rig(ctx)
    tip_length, finger_thickness = ctx.hand_shape.tip_length, ctx.hand_shape.finger_thickness
    gripper.close()
    gripper.wait()
    above = top + tip_length / 2.0 + PROBE_CLEAR
    start = np.asarray(hand.here().position[:2])
    ends = []
    try:
        for sign in (1.0, -1.0):
            n = 0
            while n * PROBE_STEP <= FEEL_REACH * ctx.cube:
                z = touch(ctx, top)
                _move(ctx, 0.0, 0.0, above - hand.here().position[2])
                hand.wait()
                if z < top + tip_length / 2.0 - TOUCH_TOL:
                    break
                _move(ctx, float(sign * PROBE_STEP * across[0]), float(sign * PROBE_STEP * across[1]), 0.0)
                hand.wait()
                n += 1
            if n == 0:
                return None
            ends.append(sign * ((n - 0.5) * PROBE_STEP - finger_thickness))
            back = start - np.asarray(hand.here().position[:2])
            _move(ctx, float(back[0]), float(back[1]), 0.0)
            hand.wait()
    finally:
        gripper.open()
        gripper.wait()
    return ends[1], ends[0]


@behaviour(
    "hand-feel-edge",
    objective="Find the top face's far edge by touch: lower the closed fingers at points across the edge the "
              "camera saw, halving the interval between a touch on the face and one off it.",
    params=(param("top", "value", doc="the height of the part's top face (mm), from the plan's location"),
            param("outward", "value", doc="unit approach-plane direction away from the camera, across the edge"),
            param("edge", "value", doc="(x, y) mm: a point of the far edge as the camera saw it")),
    assumptions=("the hand is empty and above the top face, its x axis across the edge (hand-rotate-to-parallel)",
                 "beyond the far edge nothing is as high as the top face (the grasped cube is the top one, §4.6)"),
    uses=("hand-move",),
    failures=("the fingers are not on the top face 24 mm inside the edge the camera saw",
              "the fingers are still on the top face 24 mm beyond the edge the camera saw",
              "touched something well above the part's top"),
    requires=("hand-empty",),
    knows=("threshold: the edge found to 0.5 mm",),
    senses=("z-force",), coupling=("closed-loop", "each touch, halving the interval", "the interval is under 0.5 mm"),
    section="beyond the thesis: hand-move-down-close (§4.4.1) made exact for zpick's single snap (§4.1.3)",
    family=FAMILY, level="ground",
    returns="(x, y) mm: the point of the far edge, felt, nearest to *edge*",
)
def hand_feel_edge(ctx, top: float, outward: np.ndarray, edge: np.ndarray) -> np.ndarray:
    """Why: the camera places the far edge within a few mm, and the error is mostly along its line of sight
    (the hand's x after hand-face-camera).  zget's double snap centres the part both ways and takes such an
    error out; zpick (the zed, two cubes on top) snaps once, across the jaws only, so an error along the
    hand's x stays in the part's place, and the figure's gaps are 2 mm (seeds 0-59: the zed was put a cube
    too high whenever reach was more than about 1.6 mm off along x).

    The closed fingertips' footprint is the finger width along the hand's x; they stay on the face while
    the footprint's side towards the camera is inside the edge."""
    _, gripper, _, _ = rig(ctx)
    outward = np.asarray(outward, float)
    base = np.asarray(edge, float)
    gripper.close()
    gripper.wait()
    try:
        w = crossing(ctx, top, outward, base, "hand-feel-edge")
    finally:
        _lift_and_open(ctx, top)
    return base + w * outward


def _lift_and_open(ctx, top: float) -> None:
    hand, gripper, _, _ = rig(ctx)
    _move(ctx, 0.0, 0.0, top + ctx.hand_shape.tip_length / 2.0 + PROBE_CLEAR - hand.here().position[2])
    hand.wait()
    gripper.open()
    gripper.wait()


class OffTheFace(ModuleFailure):
    """The closed fingers found no top face inside the edge the camera saw (:func:`crossing`'s first failure):
    a caller that touched off to one side of the camera's point may be past the face's side and can feel
    for the face's middle instead (hand-feel-parallel)."""


class NotARow(ModuleFailure):
    """The top face's sides felt along the hand's y are not a whole number of cubes apart (:func:`_within_face`):
    the hand is not parallel to the face's edges, whatever the two touches across the edge read."""


class StillOnTheFace(ModuleFailure):
    """The closed fingers were still on the top face as far beyond the camera's edge as :func:`crossing` may
    look (its second failure): along the edge, a face longer than a cube does not end there (the zed's bar)."""


def crossing(ctx, top: float, outward: np.ndarray, base: np.ndarray, module: str,
             search: float = EDGE_SEARCH, res: float = EDGE_RES, half: float | None = None,
             reach: float = EDGE_REACH) -> float:
    """How far beyond *base* along *outward* (mm) the top face's far edge is, felt with the closed fingers.

    Bisection between a touch on the face and one off it, from ±*search* to *res*, looking further a search
    width at a time up to *reach*; beyond that the edge the camera saw was not this face's: a named failure of
    *module*.  *half* is the closed fingers' footprint half-extent along *outward*: the finger width's half
    across the jaws (the default), the finger thickness along them.  The fingers must be closed; they are
    left above the top.
    """
    hand = ctx.hand()
    shape = ctx.hand_shape
    level = top + shape.tip_length / 2.0
    above = level + PROBE_CLEAR
    half = shape.finger_width / 2.0 if half is None else half

    def on(w: float) -> bool:
        """A touch with the footprint's near side at *w* mm beyond *base*: on the face?"""
        _move(ctx, 0.0, 0.0, above - hand.here().position[2])
        hand.wait()
        d = base + (w + half) * outward - np.asarray(hand.here().position[:2])
        _move(ctx, float(d[0]), float(d[1]), 0.0)
        hand.wait()
        z = touch(ctx, top)
        if z > level + TOUCH_TOL:
            raise ModuleFailure(module, f"touched something {z - level:.0f} mm above the part's top")
        return z > level - TOUCH_TOL

    lo, hi = -search, search
    if not on(lo):
        # the edge is further in than the camera saw: look further in, a search width at a time
        while True:
            lo, hi = lo - search, lo
            if -lo > reach:
                raise OffTheFace(module, f"the fingers are not on the top face {reach:.0f} mm "
                                         "inside the edge the camera saw")
            if on(lo):
                break
    elif on(hi):
        # the edge is further out than the camera saw (seed 337 of the reach cell): look further out
        while True:
            lo, hi = hi, hi + search
            if hi > reach:
                raise StillOnTheFace(module, f"the fingers are still on the top face {reach:.0f} "
                                             "mm beyond the edge the camera saw")
            if not on(hi):
                break
    while hi - lo > res:
        mid = 0.5 * (lo + hi)
        if on(mid):
            lo = mid
        else:
            hi = mid
    _move(ctx, 0.0, 0.0, above - hand.here().position[2])
    hand.wait()
    return 0.5 * (lo + hi)


@behaviour(
    "hand-feel-parallel",
    objective="Feel the top face's far edge at two points along it with the closed fingers, and turn the hand "
              "parallel to it when the camera's edge left it turned; then feel the face's end along the edge, "
              "and return the edge's point across from the grasped cube's middle, felt both ways.",
    params=(param("top", "value", doc="the height of the part's top face (mm), from the plan's location"),
            param("outward", "value", doc="unit approach-plane direction away from the camera, across the edge"),
            param("edge", "value", doc="(x, y) mm: a point of the far edge as the camera saw it")),
    assumptions=("the hand is empty and above the top face, its x axis roughly across the far edge",
                 "beyond the far edge nothing is as high as the top face (the grasped cube is the top one, §4.6)",
                 "the far edge is straight over the footprint's reach either side of the hand's middle"),
    uses=("hand-move", "hand-rotate"),
    failures=("the fingers are not on the top face 24 mm inside the edge the camera saw",
              "the fingers are still on the top face 24 mm beyond the edge the camera saw",
              "touched something well above the part's top",
              "the hand is still turned from the edge it feels after 6 turns",
              "the fingers are not on the top face half a cube inside the edge they felt",
              "the top face's sides along the felt edge are not a whole number of cubes apart, after an "
              "eighth of a turn"),
    requires=("hand-empty",),
    knows=("threshold: the hand parallel to the felt edge within 2°", "size: the edge felt 9 mm either side of the middle",
           "size: the face's end looked for 4 mm either side of the grasped cube's side",
           "threshold: the camera's place along the edge kept within 0.5 mm of the felt one"),
    senses=("z-force",), coupling=("closed-loop", "each touch, and each turn", "the felt edge is parallel to the jaws"),
    section="beyond the thesis: hand-rotate-to-parallel (§4.4.2) checked by touch, §3.3, §7.2",
    family=FAMILY, level="ground",
    returns="((x, y) mm: the felt far edge's point on the hand's x axis, degrees the hand turned)",
)
def hand_feel_parallel(ctx, top: float, outward: np.ndarray, edge: np.ndarray) -> tuple[np.ndarray, float]:
    """Why: hand-rotate-to-parallel makes the fingertips parallel to the edge the *camera* chose, and
    reach reports the hand's yaw as the part's.  When that edge was not the top face's far edge (figure
    4-15's ambiguity near 45° from the camera, or a corner the outline put elsewhere), the hand is turned
    20-55° from the part and nothing downstream can tell: zget's double snap turns the part a quarter turn
    when the hand was more than 45° off, so the regrasp takes another cube and zput stops a cube high
    (default cell seed 1's fork2, 53° off); zpick's single snap moves it along the hand's x (seed 7's zed).
    The touch can tell: the edge felt at two points along it gives its direction, independently of the
    camera.  Turn by it and feel again; a hand still turned after TURNS turns is a named failure.

    Along the edge the touches across it say nothing, and the place there is the camera's: 1.5-2.2 mm off on
    the zed (bathtub diagnosis seeds 13, 45, which zpick's single snap across the other axis kept, so the
    next part landed on it) and 17.9 mm on chair seed 446's ell (zget's snap then missed it).  So the face's
    end is felt too (:func:`_along_edge`), and the place moves when the touch puts it beyond ALONG_TOL."""
    hand, gripper, _, _ = rig(ctx)
    base = np.asarray(edge, float)
    sign = 1.0 if float(np.asarray(outward, float) @ sv.hand_axes(hand.here().yaw)[0]) > 0 else -1.0
    middle = None           # the face's middle, felt only once the camera's edge proved turned
    turned, turns = 0.0, 0
    reach, eighth, recentred = EDGE_REACH, False, False
    gripper.close()
    gripper.wait()
    try:
        while True:
            ax, ay = sv.hand_axes(hand.here().yaw)
            out = sign * ax
            # the two touches either side of the camera's point, or of the face's middle once it is felt
            mid = base if middle is None else base + float((middle - base) @ ay) * ay
            try:
                w1 = crossing(ctx, top, out, mid + SIDE * ay, "hand-feel-parallel", res=SIDE_RES, reach=reach)
                w2 = w1 + crossing(ctx, top, out, mid - SIDE * ay + w1 * out, "hand-feel-parallel",
                                   search=SIDE_SEARCH, res=SIDE_RES)
            except StillOnTheFace:
                if middle is not None or reach > EDGE_REACH:
                    raise
                # the hand turned near 45° from the face: along its x the face reaches past its side's line by
                # up to half the diagonal, and the footprint's corner past its modelled half-width (diagnosis
                # seed 348's ell in the pyramid, 42° off: still on the face 24 mm out); look that much further
                shape = ctx.hand_shape
                reach = (EDGE_REACH + (math.sqrt(2.0) - 1.0) * 0.5 * ctx.cube
                         + math.hypot(0.5 * shape.finger_width, shape.finger_thickness) - 0.5 * shape.finger_width)
                continue
            except OffTheFace:
                if middle is not None:
                    raise
                # SIDE to one side of the camera's point is past the face's side (the camera's point was near
                # a corner of the face: default seed 396's l1ell): feel for the face's middle, then again
                middle = _face_middle(ctx, top, base - 0.5 * ctx.cube * out, ay)
                gripper.close()
                gripper.wait()
                continue
            felt = mid + 0.5 * (w1 + w2) * out            # the edge's point across from *mid*
            angle = math.degrees(math.atan2(-sign * (w1 - w2), 2.0 * SIDE))
            # the edge's point on the line through the camera's point, across the edge (reach's lateral place)
            base = felt + float((base - felt) @ ay) * ay
            if abs(angle) < PARALLEL_TOL:
                # where along the edge: the touches so far fixed the part's place across the edge only; along
                # it the place is still the camera's (or, turned, on another edge's line), so feel the face's end
                try:
                    along = _along_edge(ctx, top, base, out, ay)
                    if not recentred and abs(float((along - mid) @ ay)) > ALONG_SEARCH:
                        # the two touches were centred off the grasped cube, one maybe past the face's end,
                        # reading its corner (sofa diagnosis seed 421's zed: 9° off read as parallel): feel
                        # again centred on the cube's middle
                        recentred, base, middle = True, along, along - 0.5 * ctx.cube * out
                        gripper.close()
                        gripper.wait()
                        continue
                    base = along
                except NotARow:
                    if eighth:
                        raise
                    # both touches read one corner of the face (sofa diagnosis seed 379's zed, the hand 39° off
                    # and felt parallel): the face is not a row of cubes along the hand's y.  An eighth of a
                    # turn puts the hand within ~6° of the face's edges either way (a cube's face is square)
                    eighth, middle = True, None
                    ctx.call("hand-rotate", 45.0)
                    hand.wait()
                    turned += 45.0
                    gripper.close()
                    gripper.wait()
                    continue
                break
            if middle is None:
                # a touch beyond the face's side reads its corner, not the edge: feel again from the middle
                middle = _face_middle(ctx, top, felt - 0.5 * ctx.cube * out, ay)
                gripper.close()
                gripper.wait()
                continue
            if turns == TURNS:
                raise ModuleFailure("hand-feel-parallel", f"the hand is still turned {angle:.0f}° from the edge it "
                                                          f"feels after {TURNS} turns")
            ctx.call("hand-rotate", angle)
            hand.wait()
            turned, turns = turned + angle, turns + 1
    finally:
        _lift_and_open(ctx, top)
    return base, turned


def _face_middle(ctx, top: float, inside: np.ndarray, across: np.ndarray) -> np.ndarray:
    """The top face's middle along *across*, felt with the closed fingers from *inside* (a point half a cube
    inside the camera's far edge), so that hand-feel-parallel's two touches either side of it stay on the
    face; *inside* itself if the fingers are not on the face there."""
    hand = ctx.hand()
    _move(ctx, 0.0, 0.0, top + ctx.hand_shape.tip_length / 2.0 + PROBE_CLEAR - hand.here().position[2])
    hand.wait()
    d = inside - np.asarray(hand.here().position[:2])
    _move(ctx, float(d[0]), float(d[1]), 0.0)
    hand.wait()
    side = feel_across(ctx, top, across)
    return inside if side is None else inside + side * across


def _within_face(ctx, top: float, edge: np.ndarray, out: np.ndarray, across: np.ndarray) -> np.ndarray:
    """*edge*, a point of the felt far edge, moved along it to the middle of the face's cube nearest to it.

    The sides are felt from half a cube inside the edge, in PROBE_STEP steps (so to ±PROBE_STEP/2); the face
    is a row of cubes between them, and the grasped cube is one of them: the camera's place says which.  It
    moves only when the touch puts that cube's middle more than PROBE_STEP/2 from the camera's place.
    """
    hand = ctx.hand()
    inside = edge - 0.5 * ctx.cube * out
    _move(ctx, 0.0, 0.0, top + ctx.hand_shape.tip_length / 2.0 + PROBE_CLEAR - hand.here().position[2])
    hand.wait()
    d = inside - np.asarray(hand.here().position[:2])
    _move(ctx, float(d[0]), float(d[1]), 0.0)
    hand.wait()
    sides = feel_sides(ctx, top, across)
    if sides is None:
        raise ModuleFailure("hand-feel-parallel", "the fingers are not on the top face half a cube inside the "
                                                  "edge they felt")
    lo, hi = sides
    n = max(1, round((hi - lo) / ctx.cube))
    # a side at feel_sides' reach was not found (the face goes on): no length to check then
    cap = (math.floor(FEEL_REACH * ctx.cube / PROBE_STEP) + 0.5) * PROBE_STEP - ctx.hand_shape.finger_thickness
    if max(-lo, hi) < cap - 1e-6 and abs(hi - lo - n * ctx.cube) > ROW_TOL:
        raise NotARow("hand-feel-parallel", f"the top face's sides along the edge it felt are {hi - lo:.0f} mm "
                                            "apart, not a whole number of cubes: the hand is turned from the part")
    if n == 1:
        at = 0.5 * (lo + hi)
    else:
        first, last = lo + 0.5 * ctx.cube, hi - 0.5 * ctx.cube
        at = min((first + k * (last - first) / (n - 1) for k in range(n)), key=abs)
    return edge + (at if abs(at) > PROBE_STEP / 2.0 else 0.0) * across


def _along_edge(ctx, top: float, edge: np.ndarray, out: np.ndarray, across: np.ndarray) -> np.ndarray:
    """*edge*, a point of the felt far edge at the camera's place along it, moved to where the touch puts the
    grasped cube along the edge.

    The camera put the grasped cube's centre half a cube along the edge from the outline's top corner, so one
    of the cube's sides along the edge is an end of the top face.  :func:`_end` feels for it near either side;
    when neither is within ALONG_SEARCH (the camera's place more than that off: chair seed 446's ell, 17.9 mm,
    or a hand turned onto another edge's line), the face's sides are felt coarsely and the place is bounded
    by them first (:func:`_within_face`), then made fine.  A face that extends beyond both of the cube's sides
    (the middle of a longer top) does not bound the place: the camera's stands.
    """
    at = _end(ctx, top, edge, out, across)
    if at is not None:
        return at
    edge = _within_face(ctx, top, edge, out, across)
    at = _end(ctx, top, edge, out, across)
    return edge if at is None else at


def _end(ctx, top: float, edge: np.ndarray, out: np.ndarray, across: np.ndarray) -> np.ndarray | None:
    """The place along the edge given by the top face's end felt within ALONG_SEARCH of the grasped cube's
    side (either side, + *across* first), by bisection to EDGE_RES with the closed fingers' footprint (the
    finger thickness either side of the tool point along the jaws); None if no end is that near.

    The place moves only when it is more than ALONG_TOL from the camera's: a touch does not trade the
    camera's fraction of a mm for its own resolution.
    """
    _, gripper, _, _ = rig(ctx)
    half = 0.5 * ctx.cube
    inside = np.asarray(edge, float) - half * out      # on the grasped cube's line along the edge, in its middle
    gripper.close()
    gripper.wait()
    for sign in (1.0, -1.0):
        d = sign * across
        try:
            s = crossing(ctx, top, d, inside + half * d, "hand-feel-parallel", search=ALONG_SEARCH, res=EDGE_RES,
                         half=ctx.hand_shape.finger_thickness, reach=ALONG_SEARCH)
        except (OffTheFace, StillOnTheFace):
            continue
        return np.asarray(edge, float) + (sign * s if abs(s) > ALONG_TOL else 0.0) * across
    return None
