"""``head-centre``: pan and tilt the stereo head until the target is in the middle of the view (thesis §7.5, appendix A).

"The camera head motions are achieved by a tight coupling of sensing and
action inside the head-centre module.  head-centre pans and tilts the camera
head to centre the view on the target.  The modules that want to move the
camera head do not have to concern themselves with keeping the object in
view" (§7.5).  The target is the aggregate of the wooden shapes (§6.8,
``head_look``); centred means its mean offset over the two cameras is within
``CENTRE_TOL`` of the width: with the cameras verged, the head's line of
sight then passes through it, whatever the distance (nearer than the verge
the left camera sees it right of its centre and the right camera left, by
the same amount).

Look and move (§6.2: the robots are position controlled "in a look and move
fashion"): look, turn by the offset over the gain, look again.  The gain (px
per degree) starts from a guess of the lens (``PX_PER_DEG``) and each turn's
observed shift refines it, so nothing about the cameras need be known.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from somass.modules.active.head_design import (CENTRE_TOL, CENTRE_TRIES, FAMILY, GAIN_MIN_TURN, GAIN_RANGE, MAX_TURN,
                                               PX_PER_DEG)
from somass.modules.active.head_look import Focus, Look, look
from somass.registry import ModuleFailure, behaviour


@dataclass(frozen=True)
class Centred:
    """What ``head-centre`` did: its turns, the offset it found first and left last (px), its gain (px/°)."""

    moves: int
    first: tuple[float, float]
    last: tuple[float, float]
    gain: float
    look: Look


def refine(gain: float, turn: np.ndarray, shift: np.ndarray) -> float:
    """The gain after a turn (pan, tilt; degrees) moved the target by *shift* (px, positive against the turn)."""
    n = float(turn @ turn)
    if n < GAIN_MIN_TURN ** 2:
        return gain
    g = float(shift @ turn) / n
    lo, hi = GAIN_RANGE
    return gain if not np.isfinite(g) else float(min(max(g, lo), hi))


#: The parts of the spec that are the loop's, shared by ``head-centre`` and ``head-centre-on`` (one loop, two targets)
LOOP_SPEC: dict = dict(
    uses=("head-rotate",),
    failures=("no object in view of either camera", "lost the target after turning",
              "the target did not settle in the middle of the view"),
    breaks=("J-valid",),
    knows=("gain: a first guess of the pixels per degree of turn (10), refined by each turn",
           "threshold: centred within 1.2 % of the width; at most 10 turns of at most 15°"),
    senses=("stereo-cameras",),
    coupling=("closed-loop", "look and move, a stereo look per turn", "the target is centred"),
    family=FAMILY, level="ground",
    returns="Centred: the turns made, the offsets found first and left (px), the gain (px/°)",
)


def centre(ctx, name: str = "head-centre", focus: Focus | None = None) -> Centred:
    """The loop of head-centre on *focus* (None: the aggregate); *name* is the module that fails."""
    seen = look(ctx, focus=focus)
    e = seen.error()
    if e is None:
        raise ModuleFailure(name, "no object in view of either camera")
    first = e
    gain = PX_PER_DEG
    tol = CENTRE_TOL * seen.size[0]
    for moves in range(CENTRE_TRIES + 1):
        if float(np.hypot(*e)) <= tol:
            return Centred(moves, (float(first[0]), float(first[1])), (float(e[0]), float(e[1])), gain, seen)
        if moves == CENTRE_TRIES:
            break
        turn = np.clip(e / gain, -MAX_TURN, MAX_TURN)
        ctx.call("head-rotate", float(turn[0]), float(turn[1]))
        seen = look(ctx, focus=focus)
        e1 = seen.error()
        if e1 is None:
            raise ModuleFailure(name, f"lost the target after turning ({turn[0]:.1f}°, {turn[1]:.1f}°)")
        gain = refine(gain, turn, e - e1)
        e = e1
    raise ModuleFailure(name, f"the target did not settle in the middle of the view in {CENTRE_TRIES} turns "
                              f"(still {float(np.hypot(*e)):.0f} px off)")


@behaviour(
    "head-centre",
    objective="Pan and tilt the stereo head until the target (the aggregate of the wooden shapes both cameras "
              "see) is in the middle of the view.",
    params=(),
    assumptions=("the target is in view of at least one camera", "the head is still",
                 "nothing but the target is wooden"),
    **LOOP_SPEC,
    section="§6.4, §6.8, §7.5, appendix A",
)
def head_centre(ctx) -> Centred:
    return centre(ctx)
