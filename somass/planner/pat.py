"""Which pushes pat a planned figure together (thesis §4.1.2, figure 4-3; Salmon 1989).

The planner's padding leaves every part a whole number of gaps further along
+x and +y than its unpadded place (:mod:`somass.planner.padding`).  Patting
closes the gaps once every part is in: ``zpat`` (``somass/modules/pat.py``)
pushes one level along one axis, the high face in to the unpadded figure's
face, then the low face out to its low face.  This file says which calls: the
levels bottom first (what stands on a level rides on it, so the level below
must be closed first), and at each level x, then y.

* The table level is pushed by the sweeping edge across all its rows at
  once: the edge stops at the level's outermost faces, so a row recessed from
  them keeps its gaps there.
* Above it the fingers push row by row; rows with the same faces share one
  call.  A row where one of the two levels above reaches beyond the level's
  face is not pushed (the fingers reach two levels up and would push that
  cube in past its place): it is listed in a comment.
"""
from __future__ import annotations

from dataclasses import dataclass

Cell = tuple[int, int, int]

#: zpat's pusher orientation per axis, as zpatget's: the edge along origin:e's x pushes across it.
E_OF_AXIS = {0: "RZ(90)", 1: "RZ(0)"}
#: Levels above a pushed level that the fingers also reach (a 70 mm finger over 30 mm levels).
REACH_UP = 2


@dataclass(frozen=True)
class PatCall:
    """One zpat: level k along axis (0 x, 1 y), faces lo..hi across, rows olo..ohi along (cubes from centre)."""

    axis: int
    k: int
    lo: float
    hi: float
    olo: float
    ohi: float


def pat_calls(cells: set[Cell], offset: tuple[int, int, int]) -> tuple[list[PatCall], list[str]]:
    """The zpat calls that pat the figure *cells* (figure coordinates; cell (i, j, k) sits at (i, j) + offset
    cubes from centre), and a note per row left unpushed."""
    ox, oy, _ = offset
    calls: list[PatCall] = []
    notes: list[str] = []
    top = max(c[2] for c in cells)
    for k in range(top + 1):
        level = [c for c in cells if c[2] == k]
        if not level:
            continue
        for axis in (0, 1):
            along, across = 1 - axis, axis
            shift = (ox, oy)
            rows: dict[int, tuple[float, float]] = {}
            for c in level:
                r = c[along]
                lo, hi = rows.get(r, (float("inf"), float("-inf")))
                rows[r] = (min(lo, c[across] - 0.5 + shift[across]), max(hi, c[across] + 0.5 + shift[across]))
            if k == 0:
                lo = min(v[0] for v in rows.values())
                hi = max(v[1] for v in rows.values())
                calls.append(PatCall(axis, 0, lo, hi, min(rows) - 0.5 + shift[along], max(rows) + 0.5 + shift[along]))
                continue
            ok = {}
            for r, (lo, hi) in sorted(rows.items()):
                above = [c for c in cells if c[along] == r and k < c[2] <= k + REACH_UP]
                if any(c[across] - 0.5 + shift[across] < lo or c[across] + 0.5 + shift[across] > hi for c in above):
                    notes.append(f"level {k}, {'xy'[along]} row {r + shift[along]}: a cube above reaches past "
                                 f"its {'xy'[across]} faces; not patted")
                    continue
                ok[r] = (lo, hi)
            run: list[int] = []
            for r in sorted(ok) + [None]:   # consecutive rows with the same faces share a call
                if run and (r is None or r != run[-1] + 1 or ok[r] != ok[run[0]]):
                    lo, hi = ok[run[0]]
                    calls.append(PatCall(axis, k, lo, hi, run[0] - 0.5 + shift[along], run[-1] + 0.5 + shift[along]))
                    run = []
                if r is not None:
                    run.append(r)
    return calls, notes
