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

The edges of the precise servo are read from the frame, not from the outline's polygon: a line fitted
through the outermost wood pixel of each row along the edge (:func:`edge_line`), good to a fraction of a
pixel where the polygon's corners move by one or two.  And the offset is taken where the blocks will meet:
the held block's edge at its bottom, carried down the gap along the line of descent (J's z column), against
the table block's edge at its top.  Taking it between the two edges' middles instead carried a few degrees'
error of J's z column over the block's height as well as the gap (some 85 px): diagnosis seed 202 stopped
5.8 mm off across the line of sight with both cameras reading under a pixel.
"""
from __future__ import annotations

import cv2
import numpy as np

from somass.modules.active.design import CAMERAS, FAMILY, LEFT, RIGHT
from somass.modules.active.seeing import Shape
from somass.modules.active.state import BlockServo
from somass.modules.stereo.seeing import wood_mask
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
#: pixels: the precise servo's "no movement" (its edges are fitted lines, good to a fraction of a pixel; at
#: the side view's 1.4-1.6 px/mm, diagnosis seeds 200-209, half a pixel is some 0.3 mm in each camera)
PRECISE_STOP_PX = 0.5
#: The rows of a shape's height its vertical edges are fitted over (the fingertips hold the held block's upper
#: corners; a top or bottom face seen shows at the ends).
EDGE_ROWS = (0.3, 0.85)
FIT_OUTLIER_PX = 1.0    #: pixels: a row within this of a line lies on it
MAX_EDGE_SLOPE = 0.2    #: pixels of x a row: a vertical edge's image leans less (a fingertip's edge more)
MIN_FIT_ROWS = 6
SUBPIXEL_SPAN = 3       #: pixels each side of a row's outermost wood pixel weighed for the sub-pixel boundary
#: The side whose vertical edges each camera aligns on (§6.6: the left camera the right edges, and vice versa).
SIDES = {LEFT: "right", RIGHT: "left"}
OTHER = {"left": "right", "right": "left"}
#: Each camera aligns on the middle of the two outer edges where it sees both, not on the thesis's one side:
#: a cube's silhouette is symmetric about its centre's image whatever its yaw, one edge is not (a yaw left of
#: 2-6° moves the outer corner 0.5-2 mm, opposite ways in the two cameras, which J reads as depth, 26° of
#: vergence making it 4-9 mm).  Measured on diagnosis seeds 200-209.
BOTH_SIDES = True


def translation(held: Shape, table: Shape) -> tuple[float, float]:
    """The shape attractor's translation of the held block's outline onto the table block's, at its centroid."""
    return attract(held.segments(), table.segments()).displacement(held.centroid)


def edge_line(bgr: np.ndarray, shape: Shape, side: str) -> tuple[float, float, float, float] | None:
    """The block's outer vertical edge on *side* as a line x = a + b·y fitted to the frame's wood: per row
    of the shape's middle (:data:`EDGE_ROWS` of its height), the boundary after the outermost wood pixel of
    the shape on that side; least squares, then again without the rows off it by more than
    :data:`FIT_OUTLIER_PX` inside it (a finger in front of the edge, a top or bottom face's outline turning
    inwards): the line most rows lie on with the fewest outside it.  Returns (a, b, y0, y1), the
    rows used, or None.

    The rows are the shape's, not the polygon's edge's: the polygon breaks an edge where a fingertip or the
    grain notches it, and a fit over a different 15-40 rows each look moved the held block's edge by 1-2 px
    between looks of a still hand (diagnosis seed 206)."""
    x0, y0, w, h = shape.bbox
    H, W = bgr.shape[:2]
    r0 = max(int(np.ceil(y0 + EDGE_ROWS[0] * h)), 0)
    r1 = min(int(np.floor(y0 + EDGE_ROWS[1] * h)), H - 1)
    c0, c1 = max(x0 - 3, 0), min(x0 + w + 3, W)
    if r1 - r0 + 1 < MIN_FIT_ROWS or c1 <= c0:
        return None
    own = np.zeros((H, W), np.uint8)
    cv2.fillPoly(own, [np.round(shape.outline).astype(np.int32).reshape(-1, 1, 2)], 1)
    own = cv2.dilate(own[r0:r1 + 1, c0:c1], np.ones((7, 7), np.uint8))
    crop = bgr[r0:r1 + 1, c0:c1]
    m = (wood_mask(crop) > 0) & (own > 0)
    red = crop[..., 2].astype(np.float32) - crop[..., 0].astype(np.float32)
    n = m.shape[1]
    ys, xs = [], []
    for i, row in enumerate(m):
        idx = np.flatnonzero(row)
        if idx.size < 2 * SUBPIXEL_SPAN:
            continue
        # the boundary to a fraction of a pixel: the pixels next to it count for the share of them that is
        # wood (their redness against the wood's just inside; the cloth's is about 0), as an anti-aliased
        # edge is drawn
        if side == "right":
            x_in = int(idx[-1]) - 1
            level = float(np.median(red[i, max(x_in - SUBPIXEL_SPAN, 0):x_in + 1]))
            out = red[i, x_in + 1:min(x_in + 1 + SUBPIXEL_SPAN, n)]
            edge = x_in + 1.0 + float(np.clip(out / max(level, 1.0), 0.0, 1.0).sum())
        else:
            x_in = int(idx[0]) + 1
            level = float(np.median(red[i, x_in:x_in + SUBPIXEL_SPAN + 1]))
            out = red[i, max(x_in - SUBPIXEL_SPAN, 0):x_in]
            edge = x_in - float(np.clip(out / max(level, 1.0), 0.0, 1.0).sum())
        ys.append(r0 + i)
        xs.append(c0 + edge)
    if len(ys) < MIN_FIT_ROWS:
        return None
    Y, X = np.array(ys, float), np.array(xs, float)
    out = 1.0 if side == "right" else -1.0
    # the silhouette's edge is the envelope: what hides part of it (a fingertip in front, a face's outline
    # turning in) only ever moves a row's outermost wood inwards.  Of the lines through two rows at least
    # a fifth of the rows apart and within MAX_EDGE_SLOPE of vertical, the one most rows lie on (within
    # FIT_OUTLIER_PX) with the fewest outside it; then least squares on the rows on it.  (Rejecting rows off
    # a first fit instead locked onto a fingertip's slanting lower edge: diagnosis seed 204, slope -0.68.)
    i, j = np.triu_indices(len(Y), k=max(len(Y) // 5, 2))
    b = (X[j] - X[i]) / (Y[j] - Y[i])
    ok = np.abs(b) <= MAX_EDGE_SLOPE
    if not ok.any():
        return None
    i, b = i[ok], b[ok]
    a = X[i] - b * Y[i]
    res = out * (X[None, :] - (a[:, None] + b[:, None] * Y[None, :]))
    score = (np.abs(res) <= FIT_OUTLIER_PX).sum(axis=1) - 3 * (res > FIT_OUTLIER_PX).sum(axis=1)
    best = int(np.argmax(score))
    keep = np.abs(res[best]) <= FIT_OUTLIER_PX
    if keep.sum() < MIN_FIT_ROWS:
        return None
    b, a = np.polyfit(Y[keep], X[keep], 1)
    return float(a), float(b), float(Y[keep].min()), float(Y[keep].max())


def contact_offset(held_line, table_line, held_bottom: float, table_top: float, vertical) -> float:
    """Pixels along the image x from where the held block's edge will meet the table block's top (its line
    at the held block's bottom, carried down the gap along *vertical*, the image of the hand's descent) to
    the table block's edge there."""
    ah, bh = held_line[:2]
    at, bt = table_line[:2]
    dx, dy = float(vertical[0]), float(vertical[1])
    slope = dx / dy if abs(dy) > 1e-9 else 0.0
    x_meet = ah + bh * held_bottom + slope * (table_top - held_bottom)
    return float(at + bt * table_top - x_meet)


def horizontal(J: np.ndarray, x: np.ndarray, perspective: bool = True) -> np.ndarray:
    """v = J⁻¹ x without its vertical (m3) part; *perspective* False takes the vertical as the image vertical."""
    A = np.array(J, dtype=float)
    if not perspective:
        A[:, 2] = (0.0, 0.0, A[2, 2])
    v = np.linalg.solve(A, np.asarray(x, dtype=float))
    v[2] = 0.0
    return v


def _servo(ctx, module: str, servo: BlockServo, step, stop_px: float = STOP_PX) -> int:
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
        if shift < stop_px:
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
        tx = []
        for k, c in enumerate(CAMERAS):
            held, table = s.held[c].shape, s.table[c].shape
            bgr = ctx.camera(c).grab(colour=True)
            s.frames += 1
            offsets = []
            for side in (SIDES[c], OTHER[SIDES[c]]):
                hl, tl = edge_line(bgr, held, side), edge_line(bgr, table, side)
                if hl is None or tl is None:
                    if side != SIDES[c]:
                        continue            # the other side only improves on the thesis's
                    who = "held" if hl is None else "table"
                    raise ModuleFailure("hand-move-above-precise",
                                        f"no vertical edge on the {side} of the {who} block in the {c} camera")
                offsets.append(contact_offset(hl, tl, held.bottom, table.top, s.cal.full[[k, 2 + k], 2]))
            tx.append(float(np.mean(offsets)) if BOTH_SIDES else offsets[0])
        A = s.cal.full[:2, :2]
        v = np.zeros(3)
        v[:2] = np.linalg.solve(A, np.array(tx))
        return v
    return _servo(ctx, "hand-move-above-precise", servo, step, PRECISE_STOP_PX)
