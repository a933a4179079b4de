"""``view-gap`` and ``view-gap-edges``: bring the head down to a side view along the mating surfaces (thesis §6.3, §7.5, appendix A).

    ;; move head while keeping object in the view until head is
    ;; almost horizontal, looking parallel to mating surfaces   (appendix A)

"The camera head moves down to get a side view that can see the edge view of
the mating surfaces (view-gap), i.e. the bottom edge of the block in the hand
and top edge of the block on the table are almost horizontal" (§6.3).

``view-gap`` (the thesis's, "quite contrived", §7.5) moves the head down
(``head-vertical``, which re-centres on the pair as it goes) until it looks
along the table block's top face: from above, that face shows as the part of
the block's outline above the tops of its vertical edges; level with it, the
outline is no taller than its vertical edges; below it, the front corner
tops the outline and the share grows again.  The head comes down in steps
proportional to the share until it is small.  The share is read from the
outline's polygon, to a pixel: some 1.5 % of the block's height, a degree of
elevation, so it cannot tell the last degrees (diagnosis seeds 200-209 ended
1-5° above the face).  The fine descent, in 3 mm steps, watches instead the
block's outline height over its width, read to a fraction of a pixel from
the frame (:func:`height_ratio`): above the face's plane the face adds to
the height, level with it and below it adds nothing, so the ratio falls and
then stops falling; the head goes back up to the first step of the plateau.  This matters for the mating: seen from
above the face, the gap is foreshortened by the face's depth (by 0.9 mm a
degree for a 40 mm block), and ``mate-blocks`` stops on the gap it sees.

``view-gap-edges`` is the alternative the author proposes (§7.5): "watch the
gap edges until they lie parallel": the held block's bottom edge and the
table block's top edge, each the longest of its kind, straight across its
block (a turned cube seen from above shows a V below and a Λ on top) and
parallel in both cameras.  A cube turned square to the head shows straight,
parallel edges from any height, so this stops at once there: the experiment
compares the two (``somass experiment stack-two-blocks --view-gap``).  The held block's
bottom, seen from below once the head is under it, hardly ever reads straight (seeds 1020-1029: 0 of 10
came down to the table without seeing it so); the module stops, failing by name, once the head is level
with the table block's top face (view-gap's test of level), a side view the mating could still use.
"""
from __future__ import annotations

import numpy as np

from somass.modules.active.attract import edge_line
from somass.modules.active.design import CAMERAS, FAMILY
from somass.modules.active.seeing import Shape, bottom_edges, slope_deg, top_edges, vertical_edges
from somass.modules.stereo.seeing import wood_mask
from somass.registry import ModuleFailure, behaviour

#: The top face's share of the table block's outline height under which the coarse descent ends.  The share
#: (the outline above the tops of its vertical edges) falls as the head comes down to the face's plane and
#: rises again below it (the front corner then tops the outline); its least is 2-3 % (the polygon's corners
#: are cut by a pixel or two).  Measured on seed 3 (docs/active.md): 6 % is some 50 mm above the plane.
COARSE_SHARE = 0.06
#: mm of head-vertical per unit of share in the coarse descent: the step is proportional to the share (a
#: share of 0.3, some 15° down at 30 cm, is a move of 60 mm), at least MIN_STEP and at most MAX_STEP.
STEP_PER_SHARE = 200.0
MIN_STEP = 6.0
MAX_STEP = 40.0
FINE_STEP = 3.0         #: mm: the fine descent's step (half a degree at 30 cm)
MAX_MOVES = 30
#: The fine descent's test of level (:func:`height_ratio`): the table block's outline height over its width,
#: summed over the two cameras, read to a fraction of a pixel.  Above the top face's plane the face adds
#: D·sin(elevation) to the height (0.005-0.01 of the ratio per 3 mm step at 35-40 cm); level with it and
#: below, nothing: the ratio stops falling.  Below the plane is where the ratio set no new least by
#: LEVEL_EPS for LEVEL_FLAT steps; the level is the first step whose ratio is within LEVEL_TOL of the
#: plateau then seen (the mean of the last LEVEL_FLAT).  Measured on diagnosis seed 202 (a 3 mm scan
#: from 4° above to 2° below, the truth's elevation beside it): the plateau's readings scatter by ±0.004.
LEVEL_EPS = 0.004
LEVEL_FLAT = 3
LEVEL_TOL = 0.006
SUBPIXEL_SPAN = 3       #: pixels above and below a column's wood weighed for its sub-pixel ends
PARALLEL_TOL = 2.0      #: degrees between the two gap edges (view-gap-edges)
STRAIGHT = 0.8          #: an edge is straight across its block when it spans this share of the block's width
EDGES_STEP = 20.0       #: mm: view-gap-edges' step down


def top_share(shape: Shape) -> float | None:
    """The share of the block's outline height above the tops of its vertical edges (its top face seen);
    None if no vertical edge is seen."""
    v = vertical_edges(shape)
    if not v:
        return None
    tops = [min(float(a[1]), float(b[1])) for a, b in v]
    h = float(shape.bbox[3])
    return max(0.0, (sum(tops) / len(tops) - shape.top) / max(h, 1.0))


def _pair(seen, cam: str, module: str) -> tuple[Shape, Shape]:
    found = seen[cam]
    if len(found) < 2:
        raise ModuleFailure(module, f"the {cam} camera does not see the two blocks apart")
    hi, lo = sorted(found, key=lambda s: s.centroid[1])[:2]
    return hi, lo


@behaviour(
    "view-gap",
    objective="Move the head down round the two blocks until it is level with the table block's top face: "
              "the face no longer shows above the block's vertical edges, its outline no taller for coming "
              "lower.",
    assumptions=("the hand holds its block above the other, both seen apart (align-blocks)",
                 "the head can come down to the blocks' height"),
    uses=("get-two-blocks-stereo", "head-vertical"),
    failures=("the two blocks are not seen apart", "not level after 30 moves",
              "the table block's outline not read"),
    knows=("threshold: the coarse descent ends under 6 % of top face; the fine one when the height ratio "
           "stops falling",
           "gain: mm of head motion per share of top face", "size: the fine step, 3 mm"),
    senses=("stereo-cameras",),
    coupling=("closed-loop", "each head move (look and move)", "the table block's top face is seen edge-on"),
    section="§6.3, §7.5, appendix A", family=FAMILY,
    returns="the head moves made",
)
def view_gap(ctx) -> int:
    share = 1.0
    moves = 0
    while True:
        share = _share(ctx)
        ctx.log(f"view-gap: the table block's top face {100 * share:.1f} % of its outline")
        if share < COARSE_SHARE:
            break
        if moves == MAX_MOVES:
            raise ModuleFailure("view-gap", f"not level with the table block after {MAX_MOVES} moves "
                                            f"(its top face still {100 * share:.0f} % of its outline)")
        try:
            ctx.call("head-vertical", -min(MAX_STEP, max(MIN_STEP, STEP_PER_SHARE * share)))
        except ModuleFailure:
            break           # the head can come no lower this way: look for the least in small steps
        moves += 1
    # fine: down in small steps through the face's plane, until the outline's height stops falling; back to
    # where it first stopped
    seen_at = [(0, _level_strict(ctx))]
    here = 0
    flat = 0
    for _ in range(MAX_MOVES):
        try:
            ctx.call("head-vertical", -FINE_STEP)
        except ModuleFailure:
            break           # the head can come no lower: the level is among the steps made
        moves += 1
        here += 1
        r = _level_strict(ctx)
        ctx.log(f"view-gap: the table block's height over width {r:.4f} at {here} fine steps down")
        least = min(v for _, v in seen_at)
        seen_at.append((here, r))
        flat = flat + 1 if r > least - LEVEL_EPS else 0
        if flat >= LEVEL_FLAT:
            break
    tail = [v for _, v in seen_at[-LEVEL_FLAT:]]
    plateau = sum(tail) / len(tail)
    level = next(k for k, v in seen_at if v <= plateau + LEVEL_TOL)
    back = here - level
    if back > 0:
        ctx.call("head-vertical", FINE_STEP * back)
        moves += 1
    return moves


def column_height(bgr: np.ndarray, shape: Shape) -> float | None:
    """The shape's mean height (pixels, to a fraction) down the middle 40 % of its columns: per column the
    wood's run, its two ends counted for the share of the pixels beyond them that is wood."""
    x0, y0, w, h = shape.bbox
    H = bgr.shape[0]
    r0, r1 = max(y0 - 4, 0), min(y0 + h + 4, H)
    crop = bgr[r0:r1]
    m = wood_mask(crop) > 0
    red = crop[..., 2].astype(np.float32) - crop[..., 0].astype(np.float32)
    k = SUBPIXEL_SPAN
    out = []
    for c in range(x0 + int(0.3 * w), x0 + int(0.7 * w) + 1):
        idx = np.flatnonzero(m[:, c])
        if idx.size < 4 * k:
            continue
        t_in, b_in = int(idx[0]) + 1, int(idx[-1]) - 1
        top = t_in - float(np.clip(red[max(t_in - k, 0):t_in, c]
                                   / max(float(np.median(red[t_in:t_in + k + 1, c])), 1.0), 0.0, 1.0).sum())
        bottom = b_in + 1 + float(np.clip(red[b_in + 1:b_in + 1 + k, c]
                                          / max(float(np.median(red[max(b_in - k, 0):b_in + 1, c])), 1.0),
                                          0.0, 1.0).sum())
        out.append(bottom - top)
    return float(np.mean(out)) if out else None


def height_ratio(bgr: np.ndarray, shape: Shape) -> float | None:
    """The block's outline height over its width between its outer vertical edges (both read to a fraction
    of a pixel): the width does not change as the head comes down to the top face's plane, the height does
    until it is level, and the ratio does not change with the distance."""
    left, right = edge_line(bgr, shape, "left"), edge_line(bgr, shape, "right")
    h = column_height(bgr, shape)
    if left is None or right is None or h is None:
        return None
    y = shape.bbox[1] + 0.6 * shape.bbox[3]
    w = (right[0] + right[1] * y) - (left[0] + left[1] * y)
    return h / w if w > 1.0 else None


def _level_strict(ctx) -> float:
    r = _level(ctx)
    assert r is not None
    return r


def _level(ctx, module: str = "view-gap", strict: bool = True) -> float | None:
    """The table block's height ratio summed over the two cameras (both eyes are at the same height); None
    if a camera's cannot be read and not *strict* (from high above, the outline's sides are no vertical
    edges)."""
    seen = ctx.call("get-two-blocks-stereo")
    total = 0.0
    for cam in CAMERAS:
        _, table = _pair(seen, cam, module)
        r = height_ratio(ctx.camera(cam).grab(colour=True), table)
        if r is None:
            if not strict:
                return None
            raise ModuleFailure(module, f"the table block's outline is not read in the {cam} camera")
        total += r
    return total


def _share(ctx) -> float:
    """The table block's top-face share, the larger of the two cameras'."""
    seen = ctx.call("get-two-blocks-stereo")
    out = []
    for cam in CAMERAS:
        _, table = _pair(seen, cam, "view-gap")
        s = top_share(table)
        out.append(1.0 if s is None else s)
    return max(out)


def gap_edges_parallel(held: Shape, table: Shape) -> float | None:
    """Degrees between the held block's bottom edge and the table block's top edge when both are straight
    across their blocks; None when either is not (a V or a Λ: the view is still from above)."""
    hb, tt = bottom_edges(held), top_edges(table)
    if not hb or not tt:
        return None
    for shape, e in ((held, hb[0]), (table, tt[0])):
        if abs(float(e[1][0] - e[0][0])) < STRAIGHT * shape.bbox[2]:
            return None
    return abs(slope_deg(*hb[0]) - slope_deg(*tt[0]))


@behaviour(
    "view-gap-edges",
    objective="Move the head down round the two blocks until the gap's edges, the held block's bottom edge "
              "and the table block's top edge, lie straight and parallel in both cameras (§7.5's alternative).",
    assumptions=("the hand holds its block above the other, both seen apart (align-blocks)",
                 "the head can come down to the blocks' height"),
    uses=("get-two-blocks-stereo", "head-vertical"),
    failures=("the two blocks are not seen apart", "the gap edges not parallel after 30 moves",
              "the gap edges not parallel when the head is level with the table block's top face (it "
              "stops there)", "the head can come no lower"),
    knows=("threshold: parallel within 2°", "size: the head's step down, 20 mm",
           "threshold: level when the table block's height ratio stops falling"),
    senses=("stereo-cameras",),
    coupling=("closed-loop", "each head move (look and move)", "the gap edges lie parallel"),
    section="§7.5", family=FAMILY,
    returns="the head moves made",
)
def view_gap_edges(ctx) -> int:
    prev: float | None = None
    fell = False
    angles: list[float | None] = []
    for moves in range(MAX_MOVES + 1):
        seen = ctx.call("get-two-blocks-stereo")
        angles = [gap_edges_parallel(*_pair(seen, cam, "view-gap-edges")) for cam in CAMERAS]
        if all(a is not None and a < PARALLEL_TOL for a in angles):
            return moves
        # below the table block's top face the edges cannot come straighter: the table block's height ratio
        # (view-gap's test of level) has stopped falling.  The head stops a step up, a usable side view, rather
        # than coming on down until head-vertical refuses (seeds 1020-1029: 2-14 mm above the table)
        # Only after it has been falling: seen from more than some 45° above, coming down makes the outline
        # taller against its width at first (40·cos + D·sin peaks there; diagnosis seeds 302, 311, 312
        # stopped 36-39 cm up on that)
        r = _level(ctx, "view-gap-edges", strict=False)
        if r is not None and prev is not None and r < prev - LEVEL_EPS:
            fell = True
        elif r is not None and prev is not None and fell:
            if moves:
                ctx.call("head-vertical", EDGES_STEP)      # back to the last look that fell: within a step
            raise ModuleFailure("view-gap-edges", "the gap edges did not lie straight and parallel "
                                                  f"({_angles(angles)}) by the time the head was level with "
                                                  "the table block's top face")
        prev = r if r is not None else prev
        if moves == MAX_MOVES:
            break
        try:
            ctx.call("head-vertical", -EDGES_STEP)
        except ModuleFailure as exc:
            raise ModuleFailure("view-gap-edges", f"the gap edges did not lie straight and parallel "
                                                  f"({_angles(angles)}) before the head could come no lower "
                                                  f"({exc.reason})") from None
    raise ModuleFailure("view-gap-edges", f"the gap edges are not parallel after {MAX_MOVES} moves")


def _angles(angles: list[float | None]) -> str:
    return ", ".join(f"{cam} {'not straight' if a is None else f'{a:.1f}°'}" for cam, a in zip(CAMERAS, angles))
