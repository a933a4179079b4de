"""The planner's stepwise refinement, with backtracking (thesis §4.1.2).

"The planning process is based upon stepwise refinement: it forms a complete
general solution at one level, and then adds constraints, solves the
consequent problems, and adds details to the plan to form the next level.
If any stage fails it backtracks" (§4.1.2).  For every cover of the figure
(stage 1, :mod:`somass.planner.solver`) — each unique cover and then its
images under the figure's symmetries, which stand differently under gravity —
the stages are tried in the thesis's order:

2. a gravitationally stable order (:mod:`somass.planner.sequence`);
3. put-down grasps with finger clearance;
4. regrasps for the 5-DOF arm (:mod:`somass.planner.regrasp`);

then padding (:mod:`somass.planner.padding`), and a check in millimetres that
the padded build has room (:mod:`somass.planner.room`).  The first cover that
passes every stage is the plan.

Finger clearance (§4.1.2: the parts "have adequate space between them for the
part acquiring operation"): an order whose fingers never go beside a placed
cube is preferred; when a cover has none (the last part of a 3×3×3 cube is
always boxed in), fingers may go between the grasped cube and a placed one and
padding leaves a *finger gap* there.  ``strict=True`` keeps the stricter rule
(no finger beside a placed cube at all).  When none does, the result says how many covers
each stage rejected, so the user learns *why* a figure cannot be built.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from somass.planner.cellfile import PlannerCell
from somass.planner.padding import finger_constraints, gaps_for, pads
from somass.planner.pieces import BY_NAME, Cell
from somass.planner.regrasp import Route, Table, _risk, reachable
from somass.planner.room import room
from somass.planner.sequence import PutGrasp, order, put_grasps
from somass.planner.shape import Shape
from somass.planner.solver import Cover

NO_ORDER = "no stable order"
NO_CLEARANCE = "no grasp clearance"
NO_REGRASP = "no regrasp"
NO_PADDING = "no padding"
NO_ROOM = "no room for the finger gaps"
REASONS = (NO_ORDER, NO_CLEARANCE, NO_REGRASP, NO_PADDING, NO_ROOM)


@dataclass(frozen=True)
class PartPlan:
    """Everything the plan says about one part."""

    part: str
    piece: str
    cells: tuple[Cell, ...]    #: its target cells in the figure
    grasp: PutGrasp            #: put-down grasp: grasped cube and hand yaw
    route: Route               #: pick yaw and regrasps from its presentation
    pad: tuple[int, int]       #: padding shift, in gaps, along x and y


@dataclass(frozen=True)
class Plan:
    shape: Shape
    cell: PlannerCell
    solution: int              #: which unique cover (1-based), as ``somass solve`` lists them
    image: int                 #: which of its images under the figure's symmetries (0: as listed)
    steps: tuple[PartPlan, ...]
    finger_gaps: int = 0       #: how many faces got a finger gap instead of a padding gap


@dataclass(frozen=True)
class PlanResult:
    plan: Plan | None
    covers_tried: int
    tally: dict[str, int] = field(default_factory=dict)
    strict: "PlanResult | None" = None   #: the search without finger gaps that came first, when it failed

    def explain(self) -> str:
        parts = [f"{n} {r}" for r, n in sorted(self.tally.items(), key=lambda kv: REASONS.index(kv[0]))]
        own = f"{self.covers_tried} cover(s) tried, rejected: " + (", ".join(parts) if parts else "none")
        if self.strict is None:
            return own
        return f"without finger gaps {self.strict.explain()}; with finger gaps {own}"


def _table(cell: PlannerCell) -> Table:
    return Table(cell.table_size[0] / 2 / cell.cube, cell.table_size[1] / 2 / cell.cube, cell.gap / cell.cube)


def plan_cover(shape: Shape, cell: PlannerCell, cells_of: dict[str, tuple[Cell, ...]],
               solution: int = 0, image: int = 0, strict: bool = False) -> tuple[Plan | None, str | None]:
    """Stages 2–4 and padding for one cover (part id → cells).  Returns (plan, None) or (None, reason)."""
    margin = cell.gap / cell.cube
    if order(cells_of, margin, None) is None:
        return None, NO_ORDER
    geo = {p: put_grasps(cells) for p, cells in cells_of.items()}
    finger = None if strict else gaps_for(cell.finger_gap, cell.gap)

    def ordered(grasps):
        """Prefer an order needing no finger gap; else (unless strict) the one needing fewest."""
        steps = order(cells_of, margin, grasps)
        if steps is None and finger is not None:
            steps = order(cells_of, margin, grasps, finger_gaps=True)
        return steps

    if ordered(lambda p: geo[p]) is None:
        return None, NO_CLEARANCE
    table = _table(cell)
    routes = {}
    usable: dict[str, list[PutGrasp]] = {}
    for p in cells_of:
        pres = cell.presentations[p]
        # One regrasp at most first; a second only for a part that needs it (upside down): cheaper.
        for depth in (1, 2):
            routes[p] = reachable(pres.cubes, pres.grasped, table, depth)
            ok = [g for g in geo[p] if g.state in routes[p]]
            if ok:
                break
        usable[p] = sorted(ok, key=lambda g: (len(routes[p][g.state].regrasps), _risk(routes[p][g.state])))
    steps = ordered(lambda p: usable[p])
    if steps is None:
        return None, NO_REGRASP
    extra = finger_constraints(steps, cells_of, finger) if finger is not None else []
    shifts = pads(cells_of, extra)
    if shifts is None:
        return None, NO_PADDING
    if extra and room(steps, cells_of, shifts, cell) is not None:
        return None, NO_ROOM
    out = []
    for s in steps:
        pres = cell.presentations[s.part]
        assert s.grasp is not None
        out.append(PartPlan(s.part, pres.piece, cells_of[s.part], s.grasp, routes[s.part][s.grasp.state],
                            shifts[s.part]))
    return Plan(shape, cell, solution, image, tuple(out), len(extra)), None


def plan_figure(shape: Shape, cell: PlannerCell, solution: int | None = None, strict: bool = False) -> PlanResult:
    """The first buildable cover of the figure (or of unique cover ``solution`` only), with the tally.

    Every cover is tried without finger gaps first; only when none builds so
    are the covers tried again allowing them (``strict``: never), so a figure
    that can be built without finger gaps always is.
    """
    first = _search(shape, cell, solution, True)
    if first.plan is not None or strict or first.covers_tried == 0:
        return first
    second = _search(shape, cell, solution, False)
    return PlanResult(second.plan, second.covers_tried, second.tally, first)


def _search(shape: Shape, cell: PlannerCell, solution: int | None, strict: bool) -> PlanResult:
    cover = Cover(shape)
    if solution is not None:
        uniq = cover.unique(limit=solution)
        if len(uniq) < solution:
            return PlanResult(None, 0, {})
        candidates = iter([(solution, uniq[solution - 1])])
    else:
        candidates = _lazily(cover)
    tally: Counter = Counter()
    tried = 0
    part_of = {name: BY_NAME[name].part for name in BY_NAME}
    for k, masks in candidates:
        images = [masks]
        first = True
        best: Plan | None = None
        i = 0
        while i < len(images):
            sol = cover.solution(images[i])
            cells_of = {part_of[p.piece]: p.cells for p in sol.placements}
            tried += 1
            plan, why = plan_cover(shape, cell, cells_of, k, i, strict)
            if plan is not None and strict:
                return PlanResult(plan, tried, dict(tally))
            if plan is not None:
                # With finger gaps, the rest of this cover's images may need fewer (or spread the
                # assembly less): the best of the orbit is kept (at most 48 covers more).
                if best is None or _spread(plan) < _spread(best):
                    best = plan
            else:
                tally[why] += 1
            if first:  # only now pay for the orbit: most figures build from the cover as listed
                images = cover.orbit(masks)
                first = False
            i += 1
        if best is not None:
            return PlanResult(best, tried, dict(tally))
    return PlanResult(None, tried, dict(tally))


def _spread(plan: Plan) -> tuple[int, int]:
    """How a plan with finger gaps is ranked: fewest finger gaps, then the smallest largest pad."""
    return plan.finger_gaps, max(max(s.pad) for s in plan.steps)


def _lazily(cover: Cover):
    """Unique covers numbered from 1: the first alone (most figures build from it), then all of them."""
    first = cover.unique(limit=1)
    if not first:
        return
    yield 1, first[0]
    for k, masks in enumerate(cover.unique()[1:], start=2):
        yield k, masks
