"""The image-plane servo's moves: hand-move-above and hand-rotate-to-parallel (thesis §4.4.1, §4.4.2, figure 7-3).

Both work in image coordinates through the map T (:mod:`.servo`), which they
improve from every move they see (self-calibration, §4.2): no camera pose,
no calibration.
"""
from __future__ import annotations

import numpy as np

from somass.modules.single import servo as sv
from somass.modules.single.design import FAMILY
from somass.modules.single.pictures import rig
from somass.modules.single.tracking import settle_tips
from somass.modules.single.views import ImageEdge, Servo
from somass.registry import ModuleFailure, behaviour, param

MOVE_TOL = 0.5          #: mm: hand-move-above stops when its estimated remaining move is smaller
PX_TOL = 0.7            #: pixels: ... or when the image error is below the centroids' noise
MIN_UPDATE = 2.0        #: mm: shorter moves do not update T (their image is mostly centroid noise)
MAX_MOVES = 10          #: hand-move-above gives up after this many moves
#: mm: hand-move-above never goes further than this: the part is within ±30 mm of its place (42 mm
#: diagonally, §4.8), and the edge the camera takes may be a hidden cube's up to 2.5 cubes (75 mm) beyond the
#: grasped cube's middle (the ell seen end-on from above 27°, figure 4-15), which hand-move-down-close then
#: feels its way back from; further than that, the fingertips or the edge were mistaken
MAX_TRAVEL = 120.0
WITHIN = 2.0            #: mm: the estimated error at which moves are counted "to 2 mm" (figure 4-14, §4.7)
#: mm added to twice MOVE_TOL for the last move's noise floor: a servo still this close after MAX_MOVES is
#: at the centroids' noise and stops as converged (set by hand with the first reach, commit db07de9).
NOISE_FLOOR_EXTRA = 0.5
MAX_STEP = 60.0         #: mm: the longest single servo move (a mistaken first T must not throw the hand far)
MIN_GAUGED_TURN = 1.0   #: degrees: a smaller commanded turn is too small to measure the rotation gain from
MIN_GAIN, MAX_GAIN = 0.33, 3.0  #: the measured turn per commanded degree is kept within these
PARALLEL_TOL = 0.8      #: degrees: parallel enough to stop (figure 7-3's criterion)
PARALLEL_LAST_TOL = 2.5  #: degrees: after MAX_ROTATIONS, parallel enough to go on
MAX_TURN = 65.0         #: degrees: a larger total turn means the part is turned past ±45° or the edge is wrong
MAX_ROTATION = 15.0     #: degrees: the largest single turn
ROTATE_DAMPING = 0.8    #: the share of the measured misalignment each turn corrects
MAX_ROTATIONS = 8       #: hand-rotate-to-parallel gives up after this many turns
#: the share of a bracket's width either end that the next turn keeps out of (so a turn narrows it by a quarter)
BRACKET_KEEP = 0.25


def probe_along(ctx, servo: Servo, m: np.ndarray) -> None:
    """A known move *m* (mm, approach plane) and back, tracked; T learns from both (equation 4.4).

    How a module checks what T says along a direction its servo moves did not explore (the line of sight,
    when the part lay across it): it moves there and looks, as the servo does (self-calibration, §4.2).
    """
    for step in (np.asarray(m, float), -np.asarray(m, float)):
        before = servo.tips.mid
        ctx.call("hand-move-track", (float(step[0]), float(step[1]), 0.0), servo)
        servo.T = sv.update(servo.T, step, servo.tips.mid - before)


@behaviour(
    "hand-move-above",
    objective="Servo the hand in the approach plane until the midpoint of its fingertips is at dest in the image: "
              "move by T⁻¹v, observe the move, update T (equations 4.1-4.5).",
    params=(param("dest", "value", doc="(x, y) image point"),
            param("servo", "value", doc="the Servo state: fingertips and the current estimate of T")),
    assumptions=("the camera does not move", "T is a fair first estimate (from the fingertip vector)"),
    uses=("hand-move-track",),
    failures=("did not converge in 10 moves",),
    requires=("camera-sees-hand", "T-valid"), ensures=("T-valid",),
    knows=("threshold: the fingertips are near dest within a few pixels",),
    senses=("camera",), coupling=("closed-loop", "each move by T⁻¹v (equations 4.1-4.5)", "the fingertips' midpoint is near dest"),
    section="§4.4.1, §4.4.2, appendix A", family=FAMILY, level="ground",
    returns="the number of moves made",
)
def hand_move_above(ctx, dest, servo: Servo) -> int:
    dest = np.asarray(dest, dtype=float)
    moves, within2, start_xy = 0, None, None
    for _ in range(MAX_MOVES + 1):
        v = dest - servo.tips.mid
        m = np.linalg.solve(servo.T, v)
        err = float(np.linalg.norm(m))
        if within2 is None and err < WITHIN:
            within2 = moves
        if err < MOVE_TOL or float(np.linalg.norm(v)) < PX_TOL:
            break
        if moves == MAX_MOVES:
            if err < 2.0 * MOVE_TOL + NOISE_FLOOR_EXTRA:        # at the centroids' noise floor: as good as it gets
                break
            raise ModuleFailure("hand-move-above", f"did not converge in {MAX_MOVES} moves "
                                                   f"(still {float(np.linalg.norm(v)):.1f} px from the goal)")
        n = float(np.linalg.norm(m))
        if n > MAX_STEP:
            m = m * (MAX_STEP / n)
        here = np.asarray(ctx.hand().here().position[:2])
        if start_xy is None:
            start_xy = here
        if float(np.linalg.norm(here + m - start_xy)) > MAX_TRAVEL:
            raise ModuleFailure("hand-move-above", f"the goal is more than {MAX_TRAVEL:.0f} mm away: "
                                                   "the fingertips or the edge were mistaken")
        before = servo.tips.mid
        ctx.call("hand-move-track", (float(m[0]), float(m[1]), 0.0), servo)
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
    uses=("hand-rotate", "camera-track-tips", "find-hand"),
    failures=("not parallel after 8 rotations",),
    requires=("hand-empty", "camera-sees-hand", "T-valid"),
    knows=("threshold: parallel within a small angle",),
    senses=("camera",), coupling=("closed-loop", "each small rotation, tracking the tips", "the fingertip line is parallel to the edge"),
    section="§4.4.2, §7.3, figure 7-3, appendix A", family=FAMILY, level="ground",
    returns="the rotation made in all (degrees)",
)
def hand_rotate_to_parallel(ctx, edge: ImageEdge, servo: Servo) -> float:
    """Why the turns are bracketed: the misalignment is read from two fingertip centroids, which move in
    pixel steps as the tips turn, so near parallel a reading jumps by two or three times the turn made (a
    0.5° turn flipping the reading from +0.9° to -0.9°, diagnosis seeds 503 and 511 of the reach chair on the
    reach cell).  A damped step with one gain then hunts round the tolerance until its turns run out.  Once
    two readings of opposite sign have been seen, the parallel lies between the two turns that gave them
    (the misalignment falls as the hand turns towards the edge): the next turn goes inside that bracket,
    and when the bracket is narrower than the tolerance the hand turns to its middle, parallel to within
    what the camera resolves (§4.4.2's loop, figure 7-3, made to converge on a step-like reading).
    """
    hand, _, _, _ = rig(ctx)
    e = sv.plane_direction(servo.T, edge.vector)
    total = 0.0
    gain = 1.0                 # measured turn per commanded degree: T is affine-accurate only, angles are not
    last = None
    above: tuple[float, float] | None = None    # (total, reading): the furthest turn read as short of parallel
    below: tuple[float, float] | None = None    # the least turn read as past it
    readings = []
    for _ in range(MAX_ROTATIONS):
        dr = _misalignment(servo, e)
        readings.append(round(dr, 1))
        if last is not None and abs(last[1]) > MIN_GAUGED_TURN:
            seen = last[0] - dr                       # how much the measured misalignment fell
            gain = min(MAX_GAIN, max(MIN_GAIN, seen / last[1])) if seen * last[1] > 0 else gain
        if abs(dr) < PARALLEL_TOL:
            return total
        if dr > 0 and (above is None or total > above[0]):
            above = (total, dr)
        elif dr < 0 and (below is None or total < below[0]):
            below = (total, dr)
        if abs(total + dr) > MAX_TURN:
            raise ModuleFailure("hand-rotate-to-parallel", f"the edge is {total + dr:.0f}° from the fingertips: "
                                                           "the part is turned further than ±45° or the edge is wrong")
        if above is not None and below is not None and abs(below[0] - above[0]) < PARALLEL_TOL:
            return _turn_to(ctx, hand, servo, total, 0.5 * (above[0] + below[0]))
        # damped: the tip centroids jitter by a pixel as the tips turn
        goal = total + max(-MAX_ROTATION, min(MAX_ROTATION, ROTATE_DAMPING * dr / gain))
        if above is not None and below is not None and above[0] < below[0]:
            goal = _inside(above, below)
        cmd = goal - total
        last = (dr, cmd)
        ctx.call("hand-rotate", cmd)
        _track_turn(ctx, hand, servo)
        total += cmd
    dr = _misalignment(servo, e)
    if abs(dr) < PARALLEL_LAST_TOL:
        return total
    if above is not None and below is not None and abs(below[0] - above[0]) < PARALLEL_LAST_TOL:
        return _turn_to(ctx, hand, servo, total, 0.5 * (above[0] + below[0]))
    raise ModuleFailure("hand-rotate-to-parallel", f"not parallel to the edge after {MAX_ROTATIONS} rotations "
                                                   f"(read {readings + [round(dr, 1)]}°)")


def _misalignment(servo: Servo, e: np.ndarray) -> float:
    """The angle (degrees) from the fingertip line to the edge, both mapped into the approach plane by T."""
    return sv.line_angle(sv.plane_direction(servo.T, servo.tips.vector), e)


def _inside(above: tuple[float, float], below: tuple[float, float]) -> float:
    """The next turn's goal inside the bracket [above, below]: where the readings' line crosses zero, kept
    in the bracket's middle half so that every turn narrows it by a quarter at least."""
    (a, da), (b, db) = above, below
    cross = a + (b - a) * da / (da - db)
    lo, hi = a + BRACKET_KEEP * (b - a), b - BRACKET_KEEP * (b - a)
    return min(hi, max(lo, cross))


def _turn_to(ctx, hand, servo: Servo, total: float, goal: float) -> float:
    """Turn the hand from *total* to *goal* (degrees turned in all), tracking the tips; returns *goal*."""
    ctx.call("hand-rotate", goal - total)
    _track_turn(ctx, hand, servo)
    return goal


def _track_turn(ctx, hand, servo: Servo) -> None:
    """Follow the fingertips through a turn; a lost track is found again (hand-move-track-improve's way)."""
    tips = ctx.call("camera-track-tips", servo.tips, servo.threshold)
    if tips is None:
        hand.wait()
        servo.recoveries += 1
        servo.tips = ctx.call("find-hand")
        settle_tips(ctx, servo)
        tips = servo.tips
    servo.tips = tips
    servo.rotations += 1
