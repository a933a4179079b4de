"""Padding gaps between parts (thesis §4.1.2, figure 4-3).

"The planner deals with the tolerance of the parts when they are placed into
the final assembly by leaving gaps between them, called *padding* spaces"
(§4.1.2).  Each part is put down shifted from its nominal place by a whole
number of gaps along x and along y (zpcalc's ``padx``/``pady``).  Wherever a
cube of part P has a cube of another part Q as its +x neighbour, Q must be
shifted at least one gap further along x than P, so a part a little too big
never lands on its neighbour; likewise along y.  These are difference
constraints; the smallest shifts are the longest paths in the constraint
graph.  A cycle (two parts interleaved along one axis, each on both sides of
the other) leaves no way to pad, and the cover is rejected.

Parts are not padded vertically: each comes to rest on its support (``drop``).
"""
from __future__ import annotations

from graphlib import CycleError, TopologicalSorter


def pads(cells_of: dict[str, tuple]) -> dict[str, tuple[int, int]] | None:
    """Per part, its (x, y) shift in gaps; None when some axis has a cycle."""
    owner = {c: p for p, cells in cells_of.items() for c in cells}
    out = {p: [0, 0] for p in cells_of}
    for axis in (0, 1):
        after: dict[str, set[str]] = {p: set() for p in cells_of}   # q -> the parts q must be padded after
        for c, p in owner.items():
            n = list(c)
            n[axis] += 1
            q = owner.get(tuple(n))
            if q is not None and q != p:
                after[q].add(p)
        try:
            order = list(TopologicalSorter(after).static_order())
        except CycleError:
            return None
        for q in order:
            out[q][axis] = max((out[p][axis] + 1 for p in after[q]), default=0)
    return {p: (v[0], v[1]) for p, v in out.items()}
