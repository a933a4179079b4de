"""Putting the held block above the other by the shape attractor: ``hand-move-above-approximate`` and ``-precise`` (thesis §6.6, §8.6, appendix A).

"We use the block on the table as the goal to attract the block in the
hand.  The translation vectors from both cameras are used to control the
movement of the hand to put one block above the other.  The height ... is
controlled separately ... because the translation vectors calculated are
actually for transferring one block into the other rather than above it"
(§6.6).  In each camera the shape attractor (§8.6,
:func:`somass.vision.attractor.attract`) gives the translation t that takes
the held block's outline onto the table block's; x = (t_x,L, t_x,R, t_y,L)
as chapter 5's point, v = J⁻¹ x, and the hand moves by v without its m3
part: what is left after taking out "into" is "above".

Perspective (§6.6): "when the camera head ... zooms in and looks down, the
image projection becomes subject to perspective distortion ... vertical lines
will verge to a vanishing point.  Therefore the vertical alignment must be
compensated by a factor ... extracted from the self-calibration matrix
(z-axis calibration)".  J's third column is the image of a vertical motion
of the hand here, lean and all; solving with it takes out exactly the part
of t that is vertical.  With ``perspective`` off, the vertical is taken to
be the image vertical (an orthographic camera, the thesis's general
assumption): J's z column is replaced by a pure y_L motion, and whatever
x-lean the vertical has is left in the horizontal move.

``hand-move-above-precise`` is the same with the vertical edges only: "in
the left camera, the right vertical edges are used, and vice versa for the
right camera" (§6.6); the fingers hide part of the held block's outline, its
side edges stay clear.  Seen from the side, only the x of each camera says
anything horizontal: in each camera the offset is taken across the line the
held block would come down along, J's z column again (a head looking a few
degrees up or down tilts the image of the vertical: over 10 cm of height a
pure x alignment was 17 mm off, seed 3), and the two offsets are solved
through J's 2×2 horizontal block.  Both stop when the next move would shift the image less than
:data:`STOP_PX` (appendix A: "until no movement").
"""
from __future__ import annotations

import numpy as np

from somass.modules.active.design import CAMERAS, FAMILY, LEFT, RIGHT
from somass.modules.active.seeing import Shape, side_edges
from somass.modules.active.state import BlockServo
from somass.modules.stereo.calibrate import updated
from somass.registry import ModuleFailure, behaviour, param
from somass.vision.attractor import attract

STOP_PX = 1.2           #: pixels: a step whose predicted image motion is smaller is "no movement" (the attractor
#: on outlines a pixel or two across is noisier than chapter 5's centroids: 0.6 px left seed 3 dithering)
MAX_MOVES = 12          #: either servo gives up after this many moves
#: pixels: a servo that has cut its steps to the least gain and still dithers by less than this has arrived
#: as near as its looks can tell (seed 7: 2.7 px after 12 moves, the attractor's noise on a notched outline)
SETTLED_PX = 4.0
MIN_UPDATE_PX = 8.0     #: pixels: a move that showed less than this does not correct J (noise, backlash)
MIN_GAIN = 0.25         #: the least share of J⁻¹'s step a move takes once steps stop closing in
MAX_STEP_PX = 120.0     #: pixels: a step J⁻¹ asks for beyond this is cut to it (J is linear only nearby)
#: The side whose vertical edges each camera aligns on (§6.6: the left camera the right edges, and vice versa).
SIDES = {LEFT: "right", RIGHT: "left"}


def translation(held: Shape, table: Shape) -> tuple[float, float]:
    """The shape attractor's translation of the held block's outline onto the table block's, at its centroid."""
    return attract(held.segments(), table.segments()).displacement(held.centroid)


def outer_edge(shape: Shape, side: str):
    """The block's outermost vertical edge on *side* (its silhouette there), or None."""
    edges = side_edges(shape, side)
    if not edges:
        return None
    pick = max if side == "right" else min
    return pick(edges, key=lambda e: 0.5 * (e[0][0] + e[1][0]))


def edge_offset(held: Shape, table: Shape, side: str, vertical) -> float:
    """Pixels, along the image x, from the line the held block's outer vertical edge on *side* would come
    down along (the image of the hand's vertical motion, *vertical* = (dx, dy) per unit of m3) to the table
    block's outer edge on that side.

    With one edge each, the shape attractor's translation (8.28 for a single pair) is the vector between the
    edges' middles; it is taken across the line of descent.
    """
    he, te = outer_edge(held, side), outer_edge(table, side)
    if he is None or te is None:
        who = "held" if he is None else "table"
        raise ValueError(f"no vertical edge on the {side} of the {who} block")
    tx, ty = 0.5 * (te[0] + te[1]) - 0.5 * (he[0] + he[1])
    dx, dy = float(vertical[0]), float(vertical[1])
    return float(tx - (dx / dy) * ty) if abs(dy) > 1e-9 else float(tx)


def horizontal(J: np.ndarray, x: np.ndarray, perspective: bool = True) -> np.ndarray:
    """v = J⁻¹ x without its vertical (m3) part; *perspective* False takes the vertical as the image vertical."""
    A = np.array(J, dtype=float)
    if not perspective:
        A[:, 2] = (0.0, 0.0, A[2, 2])
    v = np.linalg.solve(A, np.asarray(x, dtype=float))
    v[2] = 0.0
    return v


def _servo(ctx, module: str, servo: BlockServo, step) -> int:
    """Look, *step* (the motor move the look asks for, or None when there is nothing to see), move; repeat."""
    if servo.cal is None:
        raise ModuleFailure(module, "no J for this view (calibrate-with-block first)")
    expect = None
    gain, last = 1.0, None
    made, before = None, None
    shift = float("inf")
    for moves in range(MAX_MOVES + 1):
        servo = ctx.call("track-blocks", servo, expect)
        now = servo.image()
        if made is not None and float(np.linalg.norm((now - before)[:3])) > MIN_UPDATE_PX:
            servo.cal = updated(servo.cal, made, now - before)       # what the move really did (§9.2)
        v = step(servo)
        seen = servo.cal.full @ v
        shift = float(np.linalg.norm(seen[:3]))
        if shift < STOP_PX:
            servo.goals.append((module, moves))
            return moves
        if moves == MAX_MOVES:
            if gain <= MIN_GAIN and shift < SETTLED_PX:
                servo.goals.append((module, moves))     # dithering by a few pixels at the least gain: there
                return moves
            break
        if last is not None and shift > 0.7 * last:
            gain = max(MIN_GAIN, 0.5 * gain)     # not closing in: backlash or a J made elsewhere
        last = shift
        v = v * gain
        if shift * gain > MAX_STEP_PX:
            v *= MAX_STEP_PX / (shift * gain)
        before, made = now, v.copy()
        ctx.call("hand-move-motors", float(v[0]), float(v[1]), 0.0)
        ctx.call("hand-rotate", -float(v[0] + v[1]))       # keep the block's yaw (the wrist turns with the arm)
        expect = servo.cal.full @ v
        servo.moves += 1
    raise ModuleFailure(module, f"the servo did not converge in {MAX_MOVES} moves (still {shift:.1f} px to go)")


@behaviour(
    "hand-move-above-approximate",
    objective="Move the held block above the block on the table: the shape attractor's translation of one "
              "outline onto the other in each camera, v = J⁻¹ x without the vertical, until no movement.",
    params=(param("servo", "value", doc="BlockServo with J for this view"),
            param("perspective", "value", doc="compensate the tilt of the vertical by J's z column (default True)")),
    assumptions=("J was made in this view (calibrate-with-block)", "the two blocks are seen apart in both cameras",
                 "the hand's vertical axis is within about ±10° of vertical (§7.4)"),
    uses=("track-blocks", "hand-move-motors", "hand-rotate"),
    failures=("no J for this view", "the servo does not converge"),
    requires=("J-valid", "part-in-hand"),
    knows=("threshold: no movement is a step under a pixel",), senses=("stereo-cameras",),
    coupling=("closed-loop", "each move (look and move)", "the next move would shift the image under a pixel"),
    section="§6.6, §8.6, appendix A", family=FAMILY, level="ground",
    returns="the moves made",
)
def hand_move_above_approximate(ctx, servo: BlockServo, perspective=True) -> int:
    def step(s: BlockServo) -> np.ndarray:
        assert s.cal is not None
        t = {c: translation(s.held[c].shape, s.table[c].shape) for c in CAMERAS}
        x = np.array([t[LEFT][0], t[RIGHT][0], t[LEFT][1]])
        return horizontal(s.cal.J, x, bool(perspective))
    return _servo(ctx, "hand-move-above-approximate", servo, step)


@behaviour(
    "hand-move-above-precise",
    objective="Move the held block precisely above the other by their vertical edges only (the right edges "
              "in the left camera, the left edges in the right), until no movement.",
    params=(param("servo", "value", doc="BlockServo with J for this view"),),
    assumptions=("the view is from the side, the vertical edges seen clearly (view-gap)",
                 "the blocks are already nearly above one another (hand-move-above-approximate)", "J is valid"),
    uses=("track-blocks", "hand-move-motors", "hand-rotate"),
    failures=("no vertical edge on the chosen side of a block", "no J for this view",
              "the servo does not converge"),
    requires=("J-valid", "part-in-hand"),
    knows=("threshold: no movement is a step under a pixel",), senses=("stereo-cameras",),
    coupling=("closed-loop", "each move (look and move)", "the next move would shift the image under a pixel"),
    section="§6.6, appendix A", family=FAMILY, level="ground",
    returns="the moves made",
)
def hand_move_above_precise(ctx, servo: BlockServo) -> int:
    def step(s: BlockServo) -> np.ndarray:
        assert s.cal is not None
        try:
            tx = [edge_offset(s.held[c].shape, s.table[c].shape, SIDES[c], s.cal.full[[k, 2 + k], 2])
                  for k, c in enumerate(CAMERAS)]
        except ValueError as exc:
            raise ModuleFailure("hand-move-above-precise", str(exc)) from None
        A = s.cal.full[:2, :2]
        v = np.zeros(3)
        v[:2] = np.linalg.solve(A, np.array(tx))
        return v
    return _servo(ctx, "hand-move-above-precise", servo, step)
