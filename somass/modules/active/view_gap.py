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
proportional to the share, then through the plane in 3 mm steps, and goes
back to where the share was least.  This matters for the mating: seen from
above the face, the gap is foreshortened by the face's depth (by 0.9 mm a
degree for a 40 mm block), and ``mate-blocks`` stops on the gap it sees.

``view-gap-edges`` is the alternative the author proposes (§7.5): "watch the
gap edges until they lie parallel": the held block's bottom edge and the
table block's top edge, each the longest of its kind, straight across its
block (a turned cube seen from above shows a V below and a Λ on top) and
parallel in both cameras.  A cube turned square to the head shows straight,
parallel edges from any height, so this stops at once there: the experiment
compares the two (``somass experiment stack-two-blocks --view-gap``).
"""
from __future__ import annotations

from somass.modules.active.design import CAMERAS, FAMILY
from somass.modules.active.seeing import Shape, bottom_edges, slope_deg, top_edges, vertical_edges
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
#: The fine descent ends when the share has risen this far above the least it has seen (the head has
#: passed the plane); the head then goes back to the middle of the steps within NEAR_LEAST of the least.
RISE = 0.015
NEAR_LEAST = 0.006
MAX_MOVES = 30
PARALLEL_TOL = 2.0      #: degrees between the two gap edges (view-gap-edges)
STRAIGHT = 0.8          #: an edge is straight across its block when it spans this share of the block's width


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
              "the face no longer shows above the block's vertical edges.",
    assumptions=("the hand holds its block above the other, both seen apart (align-blocks)",
                 "the head can come down to the blocks' height"),
    uses=("get-two-blocks-stereo", "head-vertical"),
    failures=("the two blocks are not seen apart", "not level after 30 moves"),
    knows=("threshold: the coarse descent ends under 6 % of top face; the fine one 1.5 % past the least",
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
    # fine: down in small steps through the face's plane, where the share is least; back to the least
    seen_at = [(0, share)]
    here = 0
    for _ in range(MAX_MOVES):
        try:
            ctx.call("head-vertical", -FINE_STEP)
        except ModuleFailure:
            break           # the head can come no lower: the least is among the steps made
        moves += 1
        here += 1
        s = _share(ctx)
        ctx.log(f"view-gap: the table block's top face {100 * s:.1f} % at {here} fine steps down")
        seen_at.append((here, s))
        if s > min(v for _, v in seen_at) + RISE:
            break
    least = min(v for _, v in seen_at)
    near = [k for k, v in seen_at if v <= least + NEAR_LEAST]
    back = here - sum(near) / len(near)
    if back > 0.0:
        ctx.call("head-vertical", FINE_STEP * back)
        moves += 1
    return moves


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
    failures=("the two blocks are not seen apart", "the gap edges not parallel after 30 moves"),
    knows=("threshold: parallel within 2°", "size: the head's step down"),
    senses=("stereo-cameras",),
    coupling=("closed-loop", "each head move (look and move)", "the gap edges lie parallel"),
    section="§7.5", family=FAMILY,
    returns="the head moves made",
)
def view_gap_edges(ctx) -> int:
    for moves in range(MAX_MOVES + 1):
        seen = ctx.call("get-two-blocks-stereo")
        angles = [gap_edges_parallel(*_pair(seen, cam, "view-gap-edges")) for cam in CAMERAS]
        if all(a is not None and a < PARALLEL_TOL for a in angles):
            return moves
        if moves == MAX_MOVES:
            break
        ctx.call("head-vertical", -MAX_STEP / 2.0)
    raise ModuleFailure("view-gap-edges", f"the gap edges are not parallel after {MAX_MOVES} moves")
