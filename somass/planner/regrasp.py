"""Grasps and regrasps for a 5-DOF arm (thesis §4.1.2 stages 3–4, §4.1.3 ``zmanip``).

The AdeptOne turns its hand about the vertical freely and pitches its wrist
by ±90°, nothing else (docs/architecture.md §5).  So a part picked from its presentation
can be put into the assembly directly only if its target orientation differs
from the presentation by a turn about the vertical; otherwise it goes through
the small regrasp table: "the intermediate put-down and regrasp strategy must
be found for any part that has different pick-up and put-down grasps.  The
intermediate grasp must be a gravitationally stable orientation of the part.
It takes into account the limited degrees of freedom of the robot" (§4.1.2).

**The model** (units: cubes; frames as docs/module-arguments.md).

* A *hand state* is the set of the part's cubes in hand coordinates, relative
  to the grasped cube: hand coordinates are the world's for a vertical hand at
  yaw 0, x and y horizontal, +z towards the palm.  The fingers close along
  the hand's y.  A state is a valid grasp when no cube is on the palm side
  (z > 0) and no cube is where a finger goes, (0, ±1, 0).
* A hand orientation ``Rh`` (``RZ(a)`` vertical, or ``RZ(a):RY(±90)`` side)
  maps hand coordinates into the frame of the location it is used at.
* ``zget`` needs the grasped cube free on all four sides (the double snap,
  figure 4-7); ``zpick`` only between the fingers (one snap; ``zed``).
* ``zmanip`` (one regrasp through the table) has two cases, as in plan56:
  **Straight** — put the part on the table with a side grasp, pick it up
  vertically; **Reversed** — put it down vertically, pick it up from the side.
  Each turns the part's vertical by 90°, so a part upside down needs two.
* On the regrasp table (a small square, ``[regrasp_table].size``) the part
  rests on its bottom layer; it is stable when its centre of mass lies inside
  the convex hull of the parts of its bottom faces that are over the table,
  by a margin of one padding gap.  A side grasp of a cube in the bottom layer
  needs the table to end at or before that cube's face on the hand's side,
  or the hand would hit the table top — the reason the table is small
  (§4.1.3).

Everything here is independent of the figure: the states reachable from a
presentation, with their regrasp sequences, are computed once per part.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from somass.planner.pieces import Cell, Matrix, apply

Cells = frozenset  # of Cell


def rz(deg: int) -> Matrix:
    k = (deg // 90) % 4
    c, s = ((1, 0), (0, 1), (-1, 0), (0, -1))[k]
    return ((c, -s, 0), (s, c, 0), (0, 0, 1))


def ry(deg: int) -> Matrix:
    k = (deg // 90) % 4
    c, s = ((1, 0), (0, 1), (-1, 0), (0, -1))[k]
    return ((c, 0, s), (0, 1, 0), (-s, 0, c))


def mul(a: Matrix, b: Matrix) -> Matrix:
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))  # type: ignore


def inv(m: Matrix) -> Matrix:
    return tuple(tuple(m[j][i] for j in range(3)) for i in range(3))  # type: ignore


def rotate(m: Matrix, cells) -> Cells:
    return frozenset(apply(m, c) for c in cells)


def shift(cells, d: Cell) -> Cells:
    return frozenset((c[0] + d[0], c[1] + d[1], c[2] + d[2]) for c in cells)


FINGERS = ((0, 1, 0), (0, -1, 0))
SIDES = ((1, 0, 0), (-1, 0, 0))
YAWS = (0, -90, 90, 180)   # preference order when several work
PITCHES = (-90, 90)


def valid_grasp(state: Cells) -> bool:
    """Nothing on the palm side of the grasped cube, nothing where the fingers go."""
    return all(c[2] <= 0 for c in state) and not any(f in state for f in FINGERS)


def double_snap_ok(state: Cells) -> bool:
    """``zget``'s second snap closes across the other pair of faces: those must be free too."""
    return valid_grasp(state) and not any(s in state for s in SIDES)


@dataclass(frozen=True)
class Hand:
    """A hand orientation as the plan writes it: ``RZ(yaw)`` or ``RZ(yaw):RY(pitch)``."""

    yaw: int
    pitch: int = 0

    @property
    def matrix(self) -> Matrix:
        return mul(rz(self.yaw), ry(self.pitch)) if self.pitch else rz(self.yaw)

    @property
    def side(self) -> bool:
        return self.pitch != 0

    def expr(self) -> str:
        return f"RZ({self.yaw}):RY({self.pitch})" if self.pitch else f"RZ({self.yaw})"


@dataclass(frozen=True)
class Regrasp:
    """One ``zmanip``: put with ``put`` at ``put_at``, pick again with ``get`` at ``get_at``.

    ``*_at`` are the grasped cube's (x, y) centre from the table's origin and
    its top face height above the table top, in cube units, as zmanip takes them.
    """

    case: str                          #: "Straight" or "Reversed"
    put: Hand
    put_at: tuple[float, float, int]
    get: Hand
    get_at: tuple[float, float, int]
    on_table: tuple[Cell, ...]         #: the part's cubes on the table (table frame, bottom at z = 0)


@dataclass(frozen=True)
class Route:
    """How a part gets from its presentation into a hand state: the pick yaw, then regrasps."""

    pick_yaw: int
    snap: str                          #: "zget" or "zpick"
    regrasps: tuple[Regrasp, ...]


def _hull(points):
    pts = sorted(set(points))
    if len(pts) <= 2:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def com_inside(com: tuple[float, float], squares, margin: float) -> bool:
    """Is the centre of mass inside the convex hull of the support squares by ``margin``?

    ``squares`` are (x0, y0, x1, y1) rectangles of contact.  Used both on the
    regrasp table and in the assembly (§4.1.2: "must come to rest in a
    gravitationally stable position").
    """
    corners = [(x, y) for x0, y0, x1, y1 in squares for x in (x0, x1) for y in (y0, y1)]
    hull = _hull(corners)
    if len(hull) < 3:
        return False
    for i in range(len(hull)):
        (ax, ay), (bx, by) = hull[i], hull[(i + 1) % len(hull)]
        ex, ey = bx - ax, by - ay
        length = (ex * ex + ey * ey) ** 0.5
        # hull is counter-clockwise: inside is to the left
        if (ex * (com[1] - ay) - ey * (com[0] - ax)) / length < margin:
            return False
    return True


@dataclass(frozen=True)
class Table:
    """The small regrasp table, in cube units: half its size along x and y."""

    half_x: float
    half_y: float
    margin: float

    def stable(self, cells: Cells) -> bool:
        n = len(cells)
        com = (sum(c[0] for c in cells) / n, sum(c[1] for c in cells) / n)
        if abs(com[0]) > self.half_x - self.margin or abs(com[1]) > self.half_y - self.margin:
            return False  # the support lies within the table top, so the centre of mass must too
        squares = []
        for x, y, z in cells:
            if z != 0:
                continue
            x0, x1 = max(x - 0.5, -self.half_x), min(x + 0.5, self.half_x)
            y0, y1 = max(y - 0.5, -self.half_y), min(y + 0.5, self.half_y)
            if x1 > x0 and y1 > y0:
                squares.append((x0, y0, x1, y1))
        if not squares:
            return False
        return com_inside(com, squares, self.margin)

    def side_reachable(self, cube: Cell, palm: Cell) -> bool:
        """A side grasp of ``cube`` with the palm towards ``palm`` must not run the hand into the table top."""
        if palm[2] != 0 or cube[2] != 0:
            return True
        if palm[0]:
            return palm[0] * cube[0] + 0.5 >= self.half_x - 1e-9
        return palm[1] * cube[1] + 0.5 >= self.half_y - 1e-9


#: Where the planner tries to put a part's grasped cube on the regrasp table, nearest the centre first.
PLACES = tuple(sorted(((x, y) for x in range(-2, 3) for y in range(-2, 3)), key=lambda p: (abs(p[0]) + abs(p[1]), p)))


def _regrasps_from(state: Cells, table: Table):
    """Every (regrasp, new state) one ``zmanip`` can make from a hand state, deterministic order.

    Straight: a side put (the put's yaw is redundant on a square table, so
    only the pitch varies) and a vertical pick.  Reversed: a vertical put and
    a side pick.  The grasp validity of the new state does not depend on where
    the part stands on the table, so it is tested first; then the nearest
    place where the part is stable and both grasps clear the table is taken.
    """
    out = []
    for case, puts in (("Straight", [Hand(0, p) for p in PITCHES]), ("Reversed", [Hand(0)])):
        for put in puts:
            rel = rotate(put.matrix, state)          # cubes relative to the put cube, table orientation
            lift = -min(c[2] for c in rel)
            palm1 = apply(put.matrix, (0, 0, 1))
            n = len(rel)
            cx, cy = sum(c[0] for c in rel) / n, sum(c[1] for c in rel) / n
            bx, by = table.half_x - table.margin, table.half_y - table.margin
            stable_places = [(px, py) for px, py in PLACES
                             if abs(cx + px) <= bx and abs(cy + py) <= by
                             and (not put.side or table.side_reachable((px, py, lift), palm1))
                             and table.stable(shift(rel, (px, py, lift)))]
            if not stable_places:
                continue
            gets = [Hand(y) for y in YAWS] if case == "Straight" else [Hand(y, p) for y in YAWS for p in PITCHES]
            for get in gets:
                m = get.matrix
                mi = inv(m)
                palm2 = apply(m, (0, 0, 1))
                for g2 in sorted(rel, key=lambda c: (-c[2], c)):
                    new = rotate(mi, shift(rel, (-g2[0], -g2[1], -g2[2])))
                    if not valid_grasp(new):
                        continue
                    for px, py in stable_places:
                        at2 = (g2[0] + px, g2[1] + py, g2[2] + lift)
                        if get.side and not table.side_reachable(at2, palm2):
                            continue
                        cells = shift(rel, (px, py, lift))
                        r = Regrasp(case, put, (float(px), float(py), lift + 1), get,
                                    (float(at2[0]), float(at2[1]), at2[2] + 1), tuple(sorted(cells)))
                        out.append((r, new))
                        break
    # Prefer regrasps whose side grasp holds a cube above the table top: a bottom cube can only be
    # taken from the side flush with the table's edge, which the simulated cell showed to be fragile.
    out.sort(key=lambda rn: _side_cube_on_table(rn[0]))
    return out


def _risk(route: "Route") -> int:
    """How many of a route's side grasps hold a cube resting on the table top (fewer is better)."""
    return sum(_side_cube_on_table(r) for r in route.regrasps)


def _side_cube_on_table(r: Regrasp) -> bool:
    at = r.put_at if r.put.side else r.get_at
    return at[2] == 1


@lru_cache(maxsize=None)
def reachable(presentation: tuple[Cell, ...], grasped: Cell, table: Table, max_regrasps: int = 2
              ) -> dict[Cells, Route]:
    """Every hand state a part can be brought into from its presentation, with the shortest route.

    Breadth first, so the route kept for a state has the fewest ``zmanip`` s,
    and among those the first found in the fixed preference order.
    """
    start = shift(presentation, (-grasped[0], -grasped[1], -grasped[2]))
    snap = "zget" if double_snap_ok(start) else "zpick"
    routes: dict[Cells, Route] = {}
    frontier = []
    for a in YAWS:
        s = rotate(rz(-a), start)
        if valid_grasp(s) and s not in routes:
            routes[s] = Route(a, snap, ())
            frontier.append(s)
    for _ in range(max_regrasps):
        best: dict[Cells, Route] = {}
        for st in frontier:
            base = routes[st]
            for r, new in _regrasps_from(st, table):
                if new in routes:
                    continue
                cand = Route(base.pick_yaw, base.snap, base.regrasps + (r,))
                old = best.get(new)
                if old is None or _risk(cand) < _risk(old):
                    best[new] = cand
        routes.update(best)
        frontier = list(best)
    return routes
