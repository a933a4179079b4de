"""Turning the hand to face the camera (beyond the thesis; §4.4 assumes the camera within ±15° of head-on).

The RTX stays where it stands while the hand goes to parts far to the side,
so the camera may see the fingers obliquely; ``hand-face-camera`` turns the
hand about the vertical until their image span is largest.
"""
from __future__ import annotations

import math

import numpy as np

from somass.modules.single.design import FAMILY
from somass.registry import ModuleFailure, behaviour

FACE_TRIAL = 30.0       #: degrees: hand-face-camera's trial turns either way
FACE_MAX = 90.0         #: degrees: the most it turns the hand (a quarter turn shows the fingers head-on from either side)
FACE_MIN = 8.0          #: degrees: a smaller turn is not worth making (well inside §4.4's ±15° of head-on)
FACE_FLAT = 0.1         #: the squared span varying less than this share over the trials says nothing of the turn
TINY = 1e-9             #: guards the flatness test against a zero mean square span


def _span_or_zero(ctx) -> float:
    try:
        return ctx.call("find-hand").span
    except ModuleFailure:
        return 0.0


@behaviour(
    "hand-face-camera",
    objective="Turn the hand about the vertical so that the camera sees its fingers head-on: the fingertips' "
              "image span is largest then (it goes as the cosine of the angle off head-on).",
    params=(),
    assumptions=("the hand is empty, still and in view", "the camera is within ±90° of head-on"),
    uses=("find-hand", "hand-rotate"),
    failures=("the fingertips are not seen at any of the trial turns",),
    requires=("hand-empty", "camera-sees-hand"), ensures=("camera-sees-hand",),
    knows=("threshold: trial turns of 0 and ±30° (then ±60°, 90°)",),
    senses=("camera",), coupling="sense-once",
    section="beyond the thesis (§4.4 assumes the camera within ±15° of head-on; §4.8: the camera pans ±20°)",
    family=FAMILY, level="ground",
    returns="the turn made (degrees)",
)
def hand_face_camera(ctx) -> float:
    """Why: the camera stays where the RTX stands while the hand goes to parts far to the side; seen from
    45° off head-on the fingertips shrink and, near 90°, hide one behind the other (§4.7's failure).
    Three trial turns (0, ±30°) fit the squared span (:func:`_face_turn`); when a trial loses the fingertips,
    three more (±60°, 90°) are made and the fit uses those where they were seen.  A turn of up to 90° is
    harmless: ``reach`` reports the part's yaw modulo a quarter turn (a cube's top face is square)."""
    hand = ctx.hand()
    phis = (0.0, FACE_TRIAL, -FACE_TRIAL)
    spans = []
    at = 0.0
    for phi in phis:
        ctx.call("hand-rotate", phi - at)
        hand.wait()
        at = phi
        spans.append(_span_or_zero(ctx))
    if min(spans) <= 0.0:
        # a trial lost the fingertips (one behind the other, or too small): the camera is well off head-on;
        # look further round, so that the fit has three trials where the tips were seen
        for phi in (2 * FACE_TRIAL, -2 * FACE_TRIAL, 3 * FACE_TRIAL):
            ctx.call("hand-rotate", phi - at)
            hand.wait()
            at = phi
            phis += (phi,)
            spans.append(_span_or_zero(ctx))
    if max(spans) <= 0.0:
        ctx.call("hand-rotate", -at)
        hand.wait()
        raise ModuleFailure("hand-face-camera", "the fingertips are not seen at any of the trial turns")
    best = _face_turn(phis, spans)
    ctx.call("hand-rotate", best - at)
    hand.wait()
    return best


def _face_turn(phis, spans) -> float:
    """The turn (degrees, within ±90°) that shows the fingertips head-on, from their spans at trial turns *phis*.

    The image of the fingertip vector (the hand's y axis times the span) seen from elevation ε, at an
    angle α off head-on, has length S·√(cos²α + sin²ε·sin²α); its square is linear in
    (1, cos 2φ, sin 2φ) for a turn φ, so three trials fix it and its largest value is at
    φ = ½·atan2(c₂, c₁).  Unlike a cosine fit, this sees that a camera 90° off head-on (which shows the
    two ±30° trials alike) wants a quarter turn, and that from overhead no turn is needed.  A trial
    where the fingertips were not found is left out of the fit.
    """
    seen = [(f, sp) for f, sp in zip(phis, spans) if sp > 0.0]
    if len(seen) < 3:
        return max(-FACE_MAX, min(FACE_MAX, max(seen, key=lambda t: t[1])[0]))   # too few to fit: the best trial
    sq = np.asarray([sp for _, sp in seen], float) ** 2
    A = np.array([[1.0, math.cos(math.radians(2 * f)), math.sin(math.radians(2 * f))] for f, _ in seen])
    c0, c1, c2 = np.linalg.lstsq(A, sq, rcond=None)[0]
    amp = float(np.hypot(c1, c2))
    best = 0.5 * math.degrees(math.atan2(c2, c1))
    if spans[0] <= 0.0 and amp < FACE_FLAT * max(c0, TINY):
        # seen from nearly overhead the span hardly changes, so the fit is noise; but the untouched hand
        # lost a fingertip (one behind the other: side-on): the trial furthest round shows them apart
        best = max((f for f, _ in seen), key=abs)
    elif amp < FACE_FLAT * max(c0, TINY):
        return 0.0             # the view is steep and the span says little of the turn
    # No "the span is already most of the head-on span" shortcut: from 50° above, a hand 70° off head-on
    # still shows 80 % of its span, but one fingertip stands in front of the other in the picture and
    # hides the part's corner (default cell, seed 13, b1).
    if abs(best) < FACE_MIN:
        return 0.0             # already nearly head-on
    return max(-FACE_MAX, min(FACE_MAX, best))
