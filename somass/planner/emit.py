"""Writing a plan in plan56's form (thesis figure 4-5; docs/module-arguments.md; docs/planner.md).

"After a final solution is found, the planner generates a plan incorporating
all the parameters which are required by the execution system" (§4.1.2).
The layout follows plan56: a header naming the figure, ``sinit``, the
``zjustz`` lines a get height needs, ``zpcalc`` (and the ``zjustz`` giving
its height) for every put location, then one block per part — acquire
(``zpatget``, or ``reach`` with ``--acquire reach``, §4.8), ``zget`` or
``zpick``, the ``zmanip`` regrasps with plan56's comments, ``zput`` — and
``.END``.  With ``pat`` (``somass plan --pat``) the finished figure is patted
together after the last ``zput`` (§4.1.2; :mod:`somass.planner.pat`), and the
target header leaves out the parts' pads: the figure is scored unpadded.

A second header line carries the target for ``somass run``:
``; somass-target: {json}``, one line of JSON after that fixed prefix
(keys sorted, so the output is byte-for-byte deterministic).
"""
from __future__ import annotations

import json

from somass.planner.padding import gaps_for
from somass.planner.pat import E_OF_AXIS, pat_calls
from somass.planner.plan import Plan
from somass.planner.regrasp import Hand

TARGET_PREFIX = "; somass-target: "


def num(v: float) -> str:
    """A number as plan56 writes it: ``1``, ``-1.5``, ``0.5``."""
    v = float(v)
    if v == 0:
        return "0"
    return str(int(v)) if v.is_integer() else f"{v:g}"


def target_record(plan: Plan, pat: bool = False) -> dict:
    """The machine-readable target: cells per part in figure cube coordinates, and how to place them.

    A patted plan's target has no ``pads``: its parts are scored against the unpadded figure.
    """
    nx, ny, nz = plan.shape.extent
    rec = {
        "figure": plan.shape.name,
        "cell": plan.cell.name,
        "cube": plan.cell.cube,
        "gap": plan.cell.gap,
        "origin": "centre",
        "extent": [nx, ny, nz],
        "offset": list(grid_offset(plan)),
        "cells": {s.part: [list(c) for c in sorted(s.cells)] for s in sorted(plan.steps, key=lambda s: s.part)},
        "pads": {s.part: list(s.pad) for s in sorted(plan.steps, key=lambda s: s.part)},
        "order": [s.part for s in plan.steps],
        "pieces": {s.part: s.piece for s in sorted(plan.steps, key=lambda s: s.part)},
    }
    if pat:
        del rec["pads"]
        rec["patted"] = True
    return rec


def grid_offset(plan: Plan) -> tuple[int, int, int]:
    """Cell (i, j, k) sits at (i + ox, j + oy, k) cubes from ``centre``: the footprint's middle cell
    (rounded down for an even width) over ``centre``, so every cube is on the cube grid around it."""
    nx, ny, _ = plan.shape.extent
    return (-((nx - 1) // 2), -((ny - 1) // 2), 0)


def _pick_location(part: str, grasped, yaw: int) -> str:
    loc = f"{part}.get"
    if grasped[0] or grasped[1]:
        loc += f":TRANS({num(grasped[0])}*cube,{num(grasped[1])}*cube,0)"
    return f"{loc}:RZ({yaw})"


def emit(plan: Plan, acquire: str = "zpatget", source: str | None = None, pat: bool = False) -> str:
    """The plan text (ends with a newline); with *pat*, the figure is patted together at the end."""
    if acquire not in ("zpatget", "reach"):
        raise ValueError(f"--acquire is zpatget or reach, not {acquire!r}")
    shape, cell = plan.shape, plan.cell
    ox, oy, _ = grid_offset(plan)
    L = [
        f"; This is the somass planner's plan of the {shape.name} assembly using the soma4 part set.",
        f"; Figure {source or shape.source}, unique cover {plan.solution}"
        + (f" (image {plan.image} under the figure's symmetries)" if plan.image else "")
        + f", cell {cell.name}; acquisition by {acquire}.",
        TARGET_PREFIX + json.dumps(target_record(plan, pat), sort_keys=True, separators=(",", ":")),
    ]
    if plan.finger_gaps:
        L.append(f"; {plan.finger_gaps} finger gap(s): where a finger goes beside a placed cube the padding leaves "
                 f"{gaps_for(cell.finger_gap, cell.gap)}*gap for the jaw to open (docs/planner.md); "
                 + ("patted at the end." if pat else "not patted."))
    L += [
        ";",
        "CALL sinit()",
        ";",
    ]
    for s in plan.steps:
        pres = cell.presentations[s.part]
        n = pres.grasped[2] + 1
        if abs(pres.get_z - n * cell.cube) > 1e-9:
            L.append(f"CALL zjustz({s.part}.get, {n})")
    L.append(";")
    for s in plan.steps:
        g = s.grasp.cube
        L.append(f"CALL zpcalc(centre, {s.part}.put, {num(g[0] + ox)},{num(g[1] + oy)},"
                 f"{s.pad[0]}*gap, {s.pad[1]}*gap, drop)")
        L.append(f"CALL zjustz({s.part}.put, {g[2] + 1})")
    for s in plan.steps:
        pres = cell.presentations[s.part]
        L += [";", f";----- The placing of {s.piece} -----"]
        if acquire == "reach":
            L.append(f"CALL reach({s.part}.get)")
        else:
            bottom = [c for c in pres.cubes if c[2] == 0]
            x0, x1 = min(c[0] for c in bottom) - 0.5, max(c[0] for c in bottom) + 0.5
            y0, y1 = min(c[1] for c in bottom) - 0.5, max(c[1] for c in bottom) + 0.5
            L.append(f"CALL zpatget({s.part}.get, RZ(90), {num(x0)},{num(x1)}, RZ(0), {num(y0)},{num(y1)})")
        L.append(f"CALL {s.route.snap}({_pick_location(s.part, pres.grasped, s.route.pick_yaw)})")
        if not s.route.regrasps:
            L.append("; - No regrasping required.")
        for r in s.route.regrasps:
            L.append(f"; - {r.case} case.")
            L.append(f"CALL zmanip(table, {_hand(r.put)},{_at(r.put_at)},{_hand(r.get)},{_at(r.get_at)})")
        L.append(f"CALL zput({s.part}.put:RZ({s.grasp.yaw}))")
    if pat:
        L += _pat_lines(plan)
    L += ["", ".END"]
    return "\n".join(L) + "\n"


def _pat_lines(plan: Plan) -> list[str]:
    """Patting (§4.1.2): every level, bottom first, x then y (somass.planner.pat)."""
    cells = {c for s in plan.steps for c in s.cells}
    calls, notes = pat_calls(cells, grid_offset(plan))
    L = [";", ";----- Patting: the padding gaps closed, level by level -----"]
    L += [f"; {n}" for n in notes]
    for c in calls:
        L.append(f"CALL zpat(centre, {E_OF_AXIS[c.axis]}, {c.k}, {num(c.lo)},{num(c.hi)}, {num(c.olo)},{num(c.ohi)})")
    return L


def _hand(h: Hand) -> str:
    return h.expr()


def _at(at) -> str:
    return ",".join(num(v) for v in at)
