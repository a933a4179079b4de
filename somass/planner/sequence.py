"""Assembly order and put-down grasps (thesis §4.1.2, stages 2 and 3).

"A gravitationally stable ordering of the assembly is found.  The part is to
be inserted vertically and must come to rest in a gravitationally stable
position.  Valid put-down grasps are determined.  There must be clearance for
the gripper fingers to open while releasing a part into the assembly without
clashing with other parts" (§4.1.2), and "the topmost cubie (which is to be
grasped) of each new part must not be lower than the topmost cubie of the
rest of the assembly so far".

A part may be put next when, with the parts already placed:

1. **it can be lowered vertically**: no placed cube is above any of its cubes
   in the same column (it would pass through or slide under it);
2. **it rests stably**: its centre of mass is inside the convex hull of its
   bottom faces that touch the table or a placed cube, by a margin of one
   padding gap (the padding shifts parts by a few gaps);
3. **its grasped cube is not lower** than the assembly's topmost cube;
4. **a put grasp has clearance**: a top cube and a hand yaw such that the two
   finger positions beside that cube are free of placed parts (the part's own
   cubes are excluded by the grasp itself, see :mod:`somass.planner.regrasp`);
   or, with ``finger_gaps``, a finger may go beside a placed cube and padding
   leaves a finger gap there — the parts "have adequate space between them
   for the part acquiring operation" (§4.1.2) — and the order needing the
   fewest finger gaps is taken.

The search is depth first over parts, lowest first, with failed sets of
placed parts remembered, so it is exhaustive and cheap (at most 2⁷ sets).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

from somass.planner.pieces import Cell, apply
from somass.planner.regrasp import FINGERS, YAWS, com_inside, rotate, rz, shift, valid_grasp


@dataclass(frozen=True)
class PutGrasp:
    """Where the hand takes a part at the put-down: the grasped cube (figure cell) and the hand yaw."""

    cube: Cell
    yaw: int
    state: frozenset   #: the part in hand coordinates, relative to the grasped cube
    fingers: tuple[Cell, Cell] = ((0, 0, 0), (0, 0, 0))   #: where the two fingers are, figure cells

    @staticmethod
    def make(cube: Cell, yaw: int, state: frozenset) -> "PutGrasp":
        m = rz(yaw)
        f = tuple((cube[0] + d[0], cube[1] + d[1], cube[2] + d[2]) for d in (apply(m, f) for f in FINGERS))
        return PutGrasp(cube, yaw, state, f)  # type: ignore[arg-type]


@lru_cache(maxsize=16384)
def put_grasps(cells: tuple[Cell, ...]) -> list[PutGrasp]:
    """Every geometrically valid vertical put grasp of a part at its target cells."""
    top = max(c[2] for c in cells)
    out = []
    for g in sorted((c for c in cells if c[2] == top)):
        rel = shift(cells, (-g[0], -g[1], -g[2]))
        for yaw in YAWS:
            st = rotate(rz(-yaw), rel)
            if valid_grasp(st):
                out.append(PutGrasp.make(g, yaw, st))
    return out


def resting_stable(cells, placed: set, margin: float) -> bool:
    """Does a part at ``cells`` rest stably on the table and the placed cubes?"""
    own = set(cells)
    support = tuple(c for c in cells if c[2] == 0 or ((c[0], c[1], c[2] - 1) in placed
                                                      and (c[0], c[1], c[2] - 1) not in own))
    if not support:
        return False
    return _stable_on(tuple(cells), support, margin)


@lru_cache(maxsize=65536)
def _stable_on(cells: tuple, support: tuple, margin: float) -> bool:
    """Centre of mass of ``cells`` inside the hull of the ``support`` cubes' bottom faces (memoised:
    the same part on the same support recurs across covers)."""
    squares = [(x - 0.5, y - 0.5, x + 0.5, y + 0.5) for x, y, _ in support]
    n = len(cells)
    com = (sum(c[0] for c in cells) / n, sum(c[1] for c in cells) / n)
    return com_inside(com, squares, margin)


@dataclass(frozen=True)
class Step:
    part: str
    grasp: PutGrasp | None


def order(cells_of: dict[str, tuple[Cell, ...]], margin: float,
          grasps: Callable[[str], list[PutGrasp]] | None, finger_gaps: bool = False) -> list[Step] | None:
    """A stable assembly order, each part with its put grasp; None if there is none.

    ``grasps(part)`` lists the put grasps allowed for a part in preference
    order (None: ignore grasps, stage 2 alone).  Every rule is turned into a
    bit mask over the other parts first (which parts must not be placed yet,
    which parts support it), so the depth-first search over sets of placed
    parts is a few integer operations per step.

    With ``finger_gaps`` a finger may go where a placed cube is: padding will
    leave a *finger gap* there (:mod:`somass.planner.padding`).  Then the
    order (and each part's grasp) is the one needing the fewest finger gaps
    over the whole assembly, found by dynamic programming over the sets of
    placed parts; ties go to the lowest-first order and the first grasp in
    preference order.
    """
    parts = sorted(cells_of, key=lambda p: (min(c[2] for c in cells_of[p]), max(c[2] for c in cells_of[p]), p))
    n = len(parts)
    owner = {c: i for i, p in enumerate(parts) for c in cells_of[p]}
    top = [max(c[2] for c in cells_of[p]) for p in parts]
    above = [0] * n       # parts that, once placed, block lowering part i (a cube above one of its cubes)
    supporters = [0] * n  # parts whose cubes are directly under part i's
    under: list[list[tuple[Cell, int]]] = [[] for _ in range(n)]   # (cube, supporting part or -1 = table)
    colmax: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for c, i in owner.items():
        colmax.setdefault((c[0], c[1]), []).append((c[2], i))
    for i, p in enumerate(parts):
        own = set(cells_of[p])
        for x, y, z in cells_of[p]:
            for zz, j in colmax[(x, y)]:
                if zz > z and j != i:
                    above[i] |= 1 << j
            if z == 0:
                under[i].append(((x, y, z), -1))
            elif (x, y, z - 1) not in own and (x, y, z - 1) in owner:
                j = owner[(x, y, z - 1)]
                under[i].append(((x, y, z), j))
                supporters[i] |= 1 << j
    options: list[list[tuple[int, PutGrasp]]] = []
    finger_owners: list[list[tuple[tuple[int, ...], PutGrasp]]] = []   # per option, each finger's part bit
    for i, p in enumerate(parts):
        opts, fo = [], []
        for o in (grasps(p) if grasps else []):
            block = 0
            bits = []
            for f in o.fingers:
                j = owner.get(f)
                if j is not None and j != i:
                    block |= 1 << j
                    bits.append(1 << j)
            opts.append((block, o))
            fo.append((tuple(bits), o))
        options.append(opts)
        finger_owners.append(fo)
    if grasps is not None and not finger_gaps:
        # Quick necessary test: some part must be able to go last, with everything else in place.
        highest = max(top)
        if not any(above[i] == 0 and top[i] == highest and any(block == 0 for block, _ in options[i])
                   for i in range(n)):
            return None
    cells_t = [tuple(cells_of[p]) for p in parts]
    stable_memo: dict[tuple[int, int], bool] = {}

    def stable(i: int, placed: int) -> bool:
        key = (i, placed & supporters[i])
        if key not in stable_memo:
            sup = tuple(c for c, j in under[i] if j < 0 or placed >> j & 1)
            stable_memo[key] = bool(sup) and _stable_on(cells_t[i], sup, margin)
        return stable_memo[key]

    if grasps is not None and finger_gaps:
        return _fewest_gaps(parts, above, top, finger_owners, stable)

    full = (1 << n) - 1
    failed: set[int] = set()

    def dfs(placed: int, height: int) -> list[Step] | None:
        if placed == full:
            return []
        if placed in failed:
            return None
        for i in range(n):
            bit = 1 << i
            if placed & bit or placed & above[i] or top[i] < height or not stable(i, placed):
                continue
            g = None
            if grasps is not None:
                g = next((o for block, o in options[i] if not block & placed), None)
                if g is None:
                    continue
            rest = dfs(placed | bit, max(height, top[i]))
            if rest is not None:
                return [Step(parts[i], g)] + rest
        failed.add(placed)
        return None

    return dfs(0, 0)


def _fewest_gaps(parts, above, top, finger_owners, stable) -> list[Step] | None:
    """The order needing the fewest finger gaps (see :func:`order`), or None when no stable order exists."""
    n = len(parts)
    full = (1 << n) - 1
    memo: dict[int, tuple[int, list[Step]] | None] = {}

    def best(placed: int, height: int) -> tuple[int, list[Step]] | None:
        if placed == full:
            return 0, []
        if placed in memo:   # the height is the placed parts' top: a function of ``placed``
            return memo[placed]
        found: tuple[int, list[Step]] | None = None
        for i in range(n):
            bit = 1 << i
            if placed & bit or placed & above[i] or top[i] < height or not finger_owners[i] or not stable(i, placed):
                continue
            costs = [sum(1 for b in bits if b & placed) for bits, _ in finger_owners[i]]
            cost = min(costs)
            g = finger_owners[i][costs.index(cost)][1]
            rest = best(placed | bit, max(height, top[i]))
            if rest is not None and (found is None or cost + rest[0] < found[0]):
                found = (cost + rest[0], [Step(parts[i], g)] + rest[1])
        memo[placed] = found
        return found

    r = best(0, 0)
    return None if r is None else r[1]
