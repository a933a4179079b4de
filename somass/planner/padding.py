"""Padding gaps and finger gaps between parts (thesis §4.1.2, figure 4-3).

"The planner deals with the tolerance of the parts when they are placed into
the final assembly by leaving gaps between them, called *padding* spaces"
(§4.1.2).  Each part is put down shifted from its nominal place by a whole
number of gaps along x and along y (zpcalc's ``padx``/``pady``).  Wherever a
cube of part P has a cube of another part Q as its +x neighbour, Q must be
shifted at least one gap further along x than P, so a part a little too big
never lands on its neighbour; likewise along y.

"Soma parts are placed in a stable configuration; they have adequate space
between them for the part acquiring operation" (§4.1.2), and "there must be
clearance for the gripper fingers to open while releasing a part into the
assembly".  Where a put grasp's finger goes between the grasped cube and a
cube already placed, that face gets a **finger gap** instead of one padding
gap: the whole number of gaps that holds the finger as the jaw opens
(:attr:`somass.planner.cellfile.PlannerCell.finger_gap`).

These are difference constraints, ``pad[Q] ≥ pad[P] + w``; the smallest
shifts are the longest paths in the constraint graph.  A cycle (two parts
interleaved along one axis, each on both sides of the other) leaves no way
to pad, and the cover is rejected.  A finger gap never adds a cycle: the
finger's neighbour is always the grasped cube's +axis or −axis neighbour, a
constraint already there with weight 1.

Parts are not padded vertically: each comes to rest on its support (``drop``).
"""
from __future__ import annotations

import math
from graphlib import CycleError, TopologicalSorter
from typing import Iterable

#: (P, Q, axis, w): part Q is shifted at least w gaps further along axis (0 = x, 1 = y) than part P.
Constraint = tuple[str, str, int, int]


def pads(cells_of: dict[str, tuple], extra: Iterable[Constraint] = ()) -> dict[str, tuple[int, int]] | None:
    """Per part, its (x, y) shift in gaps; None when some axis has a cycle.

    ``extra`` are further constraints, e.g. :func:`finger_constraints`; each
    raises the weight of an edge (or adds one).
    """
    owner = {c: p for p, cells in cells_of.items() for c in cells}
    out = {p: [0, 0] for p in cells_of}
    extra = list(extra)
    for axis in (0, 1):
        after: dict[str, dict[str, int]] = {p: {} for p in cells_of}   # q -> {p: w}: pad[q] >= pad[p] + w
        for c, p in owner.items():
            n = list(c)
            n[axis] += 1
            q = owner.get(tuple(n))
            if q is not None and q != p:
                after[q][p] = max(after[q].get(p, 0), 1)
        for p, q, ax, w in extra:
            if ax == axis:
                after[q][p] = max(after[q].get(p, 0), w)
        try:
            order = list(TopologicalSorter({q: set(ps) for q, ps in after.items()}).static_order())
        except CycleError:
            return None
        for q in order:
            out[q][axis] = max((out[p][axis] + w for p, w in after[q].items()), default=0)
    return {p: (v[0], v[1]) for p, v in out.items()}


def finger_constraints(steps, cells_of: dict[str, tuple], gaps: int) -> list[Constraint]:
    """The finger gaps an order needs: one constraint per finger that goes beside an already placed cube.

    ``steps`` are (part, grasp) in placing order (:class:`somass.planner.sequence.Step`);
    ``gaps`` is the finger gap in whole padding gaps.
    """
    owner: dict[tuple, str] = {}
    out: list[Constraint] = []
    for s in steps:
        g = s.grasp.cube
        for f in s.grasp.fingers:
            q = owner.get(f)
            if q is None:
                continue
            d = (f[0] - g[0], f[1] - g[1])
            axis = 0 if d[0] else 1
            out.append((s.part, q, axis, gaps) if d[axis] > 0 else (q, s.part, axis, gaps))
        for c in cells_of[s.part]:
            owner[c] = s.part
    return out


def gaps_for(width: float, gap: float) -> int | None:
    """A width in mm as a whole number of padding gaps, rounded up (None when the cell has no gap)."""
    return max(1, math.ceil(width / gap - 1e-9)) if gap > 0 else None
