"""The padded assembly in millimetres: is there room to build it? (thesis §4.1.2, figure 4-3)

Stages 2 and 3 reason on whole cells; padding then moves every part by whole
gaps, and a finger gap (:mod:`somass.planner.padding`) moves a part most of a
cube.  So the padded build is checked again where the parts really go: cube
(i, j, k) of a part with pads (px, py) has its centre over
(i·cube + px·gap, j·cube + py·gap), at level k.  In placing order, each part

1. **is lowered vertically** without a cube of it meeting a placed cube at
   its level or above (footprints overlapping, or closer than
   :data:`MIN_SEPARATION` face to face);
2. **rests stably**: its centre of mass is inside the convex hull of the
   parts of its bottom faces that lie on the table or on placed cubes, by one
   padding gap (the margin of stage 2);
3. **lets its fingers open**: "there must be clearance for the gripper
   fingers to open while releasing a part into the assembly without clashing
   with other parts" (§4.1.2).  Each finger sweeps from the grasped cube's
   face to the open jaw (``[hand].open_width``, ``finger_thickness``,
   ``finger_width``); no placed cube may be within :data:`MIN_SEPARATION` of
   that sweep at the grasped cube's level or above.

:func:`room` returns the first problem found, or None.
"""
from __future__ import annotations

from somass.planner.cellfile import PlannerCell
from somass.planner.regrasp import com_inside

MIN_SEPARATION = 1.0   #: mm: half the default padding gap
EPS = 1e-6

Box = tuple[float, float, float, float]   # x0, y0, x1, y1 (mm)


def _clash(a: Box, b: Box, sep: float) -> bool:
    """Do two footprints overlap, or face each other closer than ``sep``?"""
    ox = min(a[2], b[2]) - max(a[0], b[0])   # overlap along x (negative: a gap)
    oy = min(a[3], b[3]) - max(a[1], b[1])
    return ox > -sep + EPS and oy > -sep + EPS and (ox > sep or oy > sep)


def room(steps, cells_of: dict[str, tuple], shifts: dict[str, tuple[int, int]], cell: PlannerCell) -> str | None:
    """The first reason the padded build has no room (``"b3: ..."``), or None when it has."""
    c, gap = cell.cube, cell.gap
    h = c / 2

    def box(part, x, y) -> Box:
        px, py = shifts[part]
        cx, cy = x * c + px * gap, y * c + py * gap
        return (cx - h, cy - h, cx + h, cy + h)

    placed: list[tuple[Box, int, str]] = []
    for s in steps:
        mine = [(box(s.part, x, y), z) for x, y, z in cells_of[s.part]]
        for b, z in mine:
            for q, m, other in placed:
                if m >= z and _clash(b, q, MIN_SEPARATION):
                    return f"{s.part}: would meet {other} on its way down"
        support = []
        for b, z in mine:
            if z == 0:
                support.append(b)
                continue
            for q, m, _ in placed:
                if m == z - 1:
                    x0, y0, x1, y1 = max(b[0], q[0]), max(b[1], q[1]), min(b[2], q[2]), min(b[3], q[3])
                    if x1 - x0 > EPS and y1 - y0 > EPS:
                        support.append((x0, y0, x1, y1))
        n = len(mine)
        com = (sum((b[0] + b[2]) / 2 for b, _ in mine) / n, sum((b[1] + b[3]) / 2 for b, _ in mine) / n)
        if not support or not com_inside(com, support, gap):
            return f"{s.part}: would not rest stably where its padding puts it"
        g = s.grasp.cube
        gb = box(s.part, g[0], g[1])
        gx, gy = (gb[0] + gb[2]) / 2, (gb[1] + gb[3]) / 2
        for f in s.grasp.fingers:
            ax, ay = f[0] - g[0], f[1] - g[1]
            near, far, half = h, cell.open_width / 2 + cell.finger_thickness, cell.finger_width / 2
            if ax:
                xs = sorted((gx + ax * near, gx + ax * far))
                sweep = (xs[0], gy - half, xs[1], gy + half)
            else:
                ys = sorted((gy + ay * near, gy + ay * far))
                sweep = (gx - half, ys[0], gx + half, ys[1])
            for q, m, other in placed:
                if m >= g[2] and _clash(sweep, q, MIN_SEPARATION):
                    return f"{s.part}: a finger would meet {other} as the jaw opens"
        placed += [(b, z, s.part) for b, z in mine]
    return None
