"""``view-facing``: move the head until it faces the two blocks squarely (thesis §6.3, appendix A).

    ;; move head to face two blocks squarely
    ;; by measuring the slope of line between centroids of two objects
    while |slope| > s: head-horizontal(d)                     (appendix A)

Seen from a head that looks down, the line between the two blocks' centroids
is level in the image when they are the same distance away, and the block
that is farther is the higher one.  As in ``view-separate`` the head swings
round what it looks at, so it moves towards the side of the farther block:
the right block higher (the slope, with y down, negative) sends it right.
The step is proportional to the slope; the gain (mm of head motion per
degree of slope) starts at a guess and is corrected by what each move did
(a secant), since the distance to the blocks is not known (§6.4).
"""
from __future__ import annotations

import math

from somass.modules.active.design import CAMERAS, FAMILY
from somass.registry import ModuleFailure, behaviour

SLOPE_TOL = 3.0      #: degrees: "| slope | > s", s a small constant
#: mm of head motion per degree of slope to start with: at 60 cm from the blocks, looking 30° down, a
#: degree of slope is some two degrees of turn round them, 20 mm; half of it, so the first move undershoots.
GAIN = 10.0
MAX_STEP = 120.0     #: mm: the largest head-horizontal move
MAX_MOVES = 10


def slope(found) -> float:
    """Degrees of the line from the left block's centroid to the right one's (y down: negative = right higher)."""
    a, b = sorted(found, key=lambda s: s.centroid[0])[:2]
    return math.degrees(math.atan2(b.centroid[1] - a.centroid[1], b.centroid[0] - a.centroid[0]))


@behaviour(
    "view-facing",
    objective="Move the head sideways until the line between the two blocks' centroids is level in both "
              "cameras: the head faces the pair squarely.",
    assumptions=("both cameras see the two blocks apart (view-separate)",),
    uses=("get-two-blocks-stereo", "head-horizontal"),
    failures=("the blocks merge in a camera", "not facing after 10 moves"),
    knows=("threshold: level within 3°", "gain: the first guess of head motion per degree of slope"),
    senses=("stereo-cameras",),
    coupling=("closed-loop", "each head move (look and move)", "the line between the blocks is level"),
    section="§6.3, appendix A", family=FAMILY,
    returns="the head moves made",
)
def view_facing(ctx) -> int:
    gain = GAIN
    last_s, last_d = None, None
    s = 0.0
    for moves in range(MAX_MOVES + 1):
        seen = ctx.call("get-two-blocks-stereo")
        for cam in CAMERAS:
            if len(seen[cam]) != 2:
                raise ModuleFailure("view-facing", f"the {cam} camera sees {len(seen[cam])} shape(s), not two apart")
        s = sum(slope(seen[c]) for c in CAMERAS) / len(CAMERAS)
        if abs(s) < SLOPE_TOL:
            return moves
        if moves == MAX_MOVES:
            break
        if last_s is not None and last_d:
            change = last_s - s               # how much the slope fell for the head motion last_d
            if change * last_d * -1.0 > 0 and abs(change) > 0.5:
                gain = min(4.0 * GAIN, max(0.25 * GAIN, abs(last_d / change)))
        d = max(-MAX_STEP, min(MAX_STEP, -gain * s))
        ctx.call("head-horizontal", d)
        last_s, last_d = s, d
    raise ModuleFailure("view-facing", f"not facing the blocks after {MAX_MOVES} moves (slope {s:.1f}°)")
