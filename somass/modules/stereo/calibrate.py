"""``calibrate``: three small moves of the hand give J, the map from motor space to image space (thesis §5.2, eq. 5.6).

"J could be approximated sufficiently by measuring the result of a sequence
of independent small motions of each of the motors m1, m2, m3 and noting the
resultant changes in p" (§5.2).  With the moves as the columns of ΔM and the
image changes as the columns of ΔP, J = ΔP ΔM⁻¹ (the printed matrix 5.6 is
damaged; this is the form consistent with p = (x_L, x_R, y_L), J_ij =
Δp_i/Δm_j for axis moves).  The moves need not be along the axes.

Each move must shift the image by at least ``three_moves.MIN_SHIFT`` pixels (else
it is doubled and made again; the loop is :func:`~somass.modules.stereo.three_moves.measure`) and the three image motions must be independent:
scaled to unit length, their matrix's condition number is at most
:data:`MAX_CONDITION`, or ``calibrate`` fails by name.  The change of y_R is
kept too (a 4×3 ``full`` map): ``hand-rotate-to-parallel-fixed`` works in
either camera.
"""
from __future__ import annotations

import math

import numpy as np

from somass.modules.stereo.design import FAMILY
from somass.modules.stereo.devices import motor_arm
from somass.modules.stereo.three_moves import MAX_DOUBLINGS, MIN_SHIFT, measure
from somass.modules.stereo.views import Calibration, StereoHand
from somass.registry import ModuleFailure, behaviour, param

#: The first calibration moves (m1, m2 in degrees, m3 in mm): a shoulder or elbow degree moves the hand
#: 4-9 mm at the RTX's reach in the working area, 5-12 px at 70 cm; small enough to stay linear.
STEPS = (2.0, 2.0, 12.0)
#: The largest condition number of the three unit image motions: beyond it two of the moves look alike in
#: both cameras (a camera nearly along a motion) and J⁻¹ would amplify a pixel of noise into centimetres.
MAX_CONDITION = 25.0
#: px: the fourth move, made when the three are ill-conditioned, shows this much along the worst-seen direction
#: by the first J (twice a calibration move's least shift, so that a pixel of noise is 5 %, not 50 %)
WEAK_SHIFT = 2.0 * MIN_SHIFT


def jacobian(moves, vectors) -> np.ndarray:
    """J with vectors[k] = J @ moves[k] for the three motor motions *moves* (rows) and image changes *vectors*.

    *vectors* may have more than three components per row (y_R too): J then has as many rows.  With more
    than three moves (``calibrate``'s fourth, along the direction the three saw worst) J is their least squares.
    """
    dm = np.asarray(moves, dtype=float)
    dp = np.asarray(vectors, dtype=float)
    if dm.ndim != 2 or dm.shape[1] != 3 or dm.shape[0] < 3 or dp.shape[0] != dm.shape[0]:
        raise ValueError(f"three (or more) moves of three motors and their image changes are needed, not "
                         f"{dm.shape} and {dp.shape}")
    if dm.shape[0] == 3:
        return dp.T @ np.linalg.inv(dm.T)
    return np.linalg.lstsq(dm, dp, rcond=None)[0].T      # more moves than motors: least squares


def calibration_moves(cal) -> int:
    """The motor moves ``calibrate`` made for *cal*: one per axis, one more for each doubling, and the fourth."""
    return (sum(1 + round(math.log2(max(abs(float(cal.moves[k, k])) / STEPS[k], 1.0))) for k in range(3))
            + max(0, len(cal.moves) - 3))


def condition(vectors) -> float:
    """The condition number of the image motions (p components, three or more), each scaled to unit length."""
    v = np.asarray(vectors, dtype=float)[:, :3]
    n = np.linalg.norm(v, axis=1)
    if np.any(n < 1e-9):
        return float("inf")
    return float(np.linalg.cond((v / n[:, None]).T))


def estimate(moves, vectors, name: str = "calibrate") -> Calibration:
    """The calibration from three moves and the (x_L, x_R, y_L, y_R) changes they made; fails if ill-conditioned.

    *name* is the module that fails.
    """
    c = condition(vectors)
    if not np.isfinite(c) or c > MAX_CONDITION:
        raise ModuleFailure(name, f"J is ill-conditioned (condition {c:.1f} > {MAX_CONDITION:g}): "
                               "two of the moves look alike in both cameras")
    full = jacobian(moves, vectors)
    return Calibration(full[:3], full, np.asarray(moves, float), np.asarray(vectors, float), c)


def updated(cal: Calibration, move, seen) -> Calibration:
    """*cal* corrected by one observed motion (Broyden's rank-one update): J m now gives *seen* for *move*.

    Only J's response along *move* changes.  An m3-only move replaces J's third column by what the hand's
    vertical motion looks like here; perspective turns the image of a vertical line by a few degrees
    across the view, which over the last descent would be millimetres (§9.2 proposes updating J on the run).
    """
    m = np.asarray(move, dtype=float)
    n = float(m @ m)
    if n < 1e-12:
        return cal
    full = cal.full + np.outer(np.asarray(seen, dtype=float) - cal.full @ m, m) / n
    return Calibration(full[:3], full, cal.moves, cal.vectors, cal.condition)


#: The parts of the spec that are the three-move loop's, shared with ``calibrate-with-triangle``
LOOP_SPEC: dict = dict(
    failures=("J is ill-conditioned", "a calibration move does not show in the images"), ensures=("J-valid",),
    knows=("size: the calibration moves, a few degrees and mm", "threshold: the largest condition number of J"),
    senses=("stereo-cameras",), coupling=("closed-loop", "each calibration move", "three independent moves seen"),
    family=FAMILY, level="ground",
)


@behaviour(
    "calibrate",
    objective="Find the approximate map J between hand motion and image motion: move each motor a little, "
              "observe the three image vectors, and solve for J (equation 5.6).",
    params=(param("hand", "value", doc="StereoHand: the fingertips before the moves"),),
    assumptions=("the map is linear over the working area of one pick (§5.2)", "the cameras do not move",
                 "the hand stays in view of both cameras for small motor moves"),
    uses=("hand-move-motors", "locate-hand-stereo"),
    requires=("hand-empty", "camera-sees-hand"), **LOOP_SPEC,
    section="§5.2, §7.4, appendix A",
    returns="(Calibration, StereoHand after the moves)",
)
def calibrate(ctx, hand: StereoHand):
    motor_arm(ctx, "calibrate")
    seen = [hand]

    def look(dm):
        seen.append(ctx.call("locate-hand-stereo", seen[-1], None))
        return seen[-1].image

    def move(dm):
        ctx.call("hand-move-motors", *dm)

    m = measure("calibrate", hand.image, STEPS, move, look)
    if condition(m.vectors) <= MAX_CONDITION:
        return estimate(m.moves, m.vectors), seen[-1]
    # Two of the three motions look alike (diagnosis seed 100: m1 and m2 both along the images' x, what tells
    # them apart a few pixels of disparity).  Rather than give up or trust a J that amplifies a pixel into
    # centimetres, move once more along the image direction the three saw worst, far enough to show it.
    dm = weakest_move(m.moves, m.vectors)
    move(dm)
    before = seen[-1].image
    moves, vectors = np.vstack([m.moves, dm]), np.vstack([m.vectors, look(dm) - before])
    first = condition(m.vectors)
    c = condition(vectors)
    if not np.isfinite(c) or c > MAX_CONDITION:
        raise ModuleFailure("calibrate", f"J is ill-conditioned (condition {first:.1f} > {MAX_CONDITION:g}, and "
                                         f"{c:.1f} after a fourth move along the direction the three saw worst): "
                                         "two of the moves look alike in both cameras")
    return estimate(moves, vectors), seen[-1]


def weakest_move(moves, vectors) -> np.ndarray:
    """The motor move whose image, by the J the moves give, is :data:`WEAK_SHIFT` px along the direction of p
    the unit image motions span worst (their smallest singular vector), each motor within ``MAX_DOUBLINGS``
    doublings of its step."""
    v = np.asarray(vectors, dtype=float)[:, :3]
    unit = (v / np.linalg.norm(v, axis=1)[:, None]).T
    u = np.linalg.svd(unit)[0][:, -1]
    dm = np.linalg.solve(jacobian(moves, vectors)[:3], u) * WEAK_SHIFT
    cap = np.asarray(STEPS, dtype=float) * 2.0 ** MAX_DOUBLINGS
    return dm * min(1.0, float(np.min(cap / np.maximum(np.abs(dm), 1e-9))))

