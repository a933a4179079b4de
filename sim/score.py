"""Scoring an assembly against its target (thesis §4.1.4).

This reads the truth, so it lives in ``sim/`` and no module ever calls it.

The target is a figure on the cube grid of the assembly frame: cube
``(i, j, k)`` of the figure has its centre at ``origin : TRANS(i·c, j·c,
(k + ½)·c)``, *origin* being where the plan builds (``centre``) and *c* the
nominal cube.  That is the grid ``zpcalc`` puts grasped cubes on
(docs/module-arguments.md).  A target either names each part's cells (the
planner's header) or only the figure's cells (``--shape``), in which case the
figure may sit anywhere on the grid.

A part is **in place** when

* the cells it occupies (each cube's centre rounded to the grid) are its
  target cells (or, with only a figure, lie in the figure);
* every cube centre is within ``POSITION_TOL`` of its cell centre, shifted
  by the part's planned pads when the header gives them (``pads`` × ``gap``:
  padding and finger gaps, docs/planner.md) — a third of a cube, 10 mm: more
  than the put-down and tolerance errors (and than the plain padding gaps,
  for a target without pads), less than half a cube, so a part counted in
  place is never in the wrong cell;
* its yaw is within ``YAW_TOL`` (5°) of the grid's axes;
* it is at rest and supported: resting on what is below it, not toppled,
  not in the hand.

The assembly is **verified** when every target part is in place (and, with
only a figure, the parts together fill exactly the figure).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.support import settle
from sim.world import World
from somass.geometry import Transform

POSITION_TOL = 10.0  #: mm (a third of the 30 mm cube)
YAW_TOL = 5.0       #: degrees

Cell3 = tuple[int, int, int]


class TargetError(ValueError):
    """A target header or shape that cannot be scored against; names the field."""


@dataclass(frozen=True)
class Target:
    """What the assembly should be: per-part cells, or only the figure's cells."""

    origin: Transform
    cube: float
    parts: dict[str, frozenset[Cell3]] | None = None
    figure: frozenset[Cell3] | None = None
    name: str = ""
    #: part name -> (x, y) mm its cells are shifted by in the origin's frame: the planned padding
    #: and finger gaps (header ``pads`` times ``gap``, docs/planner.md); scored against cells + pads.
    pads: dict[str, tuple[float, float]] | None = None
    #: a stack (chapter 5, §5.3.2): the parts bottom to top, each scored on the one below (:func:`score_stack`)
    stack: tuple[str, ...] | None = None

    @staticmethod
    def from_header(data: dict, locations: dict[str, Transform], cube: float) -> "Target":
        """From the plan's ``; somass-target: {...}`` header (docs/planner.md).

        Keys (the planner's, docs/planner.md): ``cells`` (part name → list of
        ``[i, j, k]`` figure cells; ``parts`` is accepted too), ``offset``
        (added to every cell to put it on the grid around the origin, default
        ``[0, 0, 0]``), ``origin`` (a location name, default ``"centre"``, or
        ``[x, y, z, yaw]``), ``cube`` (default the cell's), ``figure`` (a name,
        or a list of cells when no part cells are given).
        """
        if not isinstance(data, dict):
            raise TargetError("somass-target: expected a JSON object")
        origin = data.get("origin", "centre")
        if isinstance(origin, str):
            if origin not in locations:
                raise TargetError(f"somass-target: field origin: no location named {origin!r} in the cell")
            o = locations[origin]
        elif isinstance(origin, list) and len(origin) == 4 and all(isinstance(v, (int, float)) for v in origin):
            o = Transform.xyz_rz(*[float(v) for v in origin])
        else:
            raise TargetError("somass-target: field origin: expected a location name or [x, y, z, yaw]")

        def cells(v, where) -> frozenset[Cell3]:
            if not isinstance(v, list) or not all(
                    isinstance(c, list) and len(c) == 3 and all(isinstance(x, int) for x in c) for c in v):
                raise TargetError(f"somass-target: field {where}: expected a list of [i, j, k] integer cells")
            return frozenset(tuple(c) for c in v)

        off = data.get("offset", [0, 0, 0])
        if not (isinstance(off, list) and len(off) == 3 and all(isinstance(v, (int, float)) for v in off)
                and all(float(v).is_integer() for v in off)):
            raise TargetError("somass-target: field offset: expected 3 whole numbers")
        d = tuple(int(v) for v in off)

        def moved(cs: frozenset[Cell3]) -> frozenset[Cell3]:
            return frozenset((c[0] + d[0], c[1] + d[1], c[2] + d[2]) for c in cs)

        if "stack" in data:
            st = data["stack"]
            if not (isinstance(st, list) and len(st) >= 2 and all(isinstance(n, str) for n in st)):
                raise TargetError("somass-target: field stack: expected a list of two or more part names, bottom first")
            c = data.get("cube", cube)
            if not isinstance(c, (int, float)) or c <= 0:
                raise TargetError("somass-target: field cube: expected a positive number")
            return Target(o, float(c), stack=tuple(st), name="stack")
        parts = None
        key = "cells" if "cells" in data else "parts"
        if key in data:
            if not isinstance(data[key], dict):
                raise TargetError(f"somass-target: field {key}: expected an object of part name -> cells")
            parts = {str(k): moved(cells(v, f"{key}.{k}")) for k, v in data[key].items()}
        figure = data.get("figure")
        figure = moved(cells(figure, "figure")) if isinstance(figure, list) else None
        if parts is None and figure is None:
            raise TargetError("somass-target: needs parts or figure")
        c = data.get("cube", cube)
        if not isinstance(c, (int, float)) or c <= 0:
            raise TargetError("somass-target: field cube: expected a positive number")
        name = data.get("figure") if isinstance(data.get("figure"), str) else data.get("name", "")
        pads = None
        if "pads" in data:
            g, pv = data.get("gap", 0.0), data["pads"]
            if not isinstance(g, (int, float)) or isinstance(g, bool) or g < 0:
                raise TargetError("somass-target: field gap: expected a number >= 0 (mm)")
            if not isinstance(pv, dict) or not all(
                    isinstance(v, list) and len(v) == 2 and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                                for x in v) for v in pv.values()):
                raise TargetError("somass-target: field pads: expected an object of part name -> [px, py] gaps")
            pads = {str(k): (float(v[0]) * g, float(v[1]) * g) for k, v in pv.items()}
        return Target(o, float(c), parts, figure, str(name), pads)


@dataclass(frozen=True)
class PartScore:
    name: str
    position_error: float     #: mm, the worst cube's distance from its cell centre
    yaw_error: float          #: degrees from the grid's axes
    cells: tuple[Cell3, ...]  #: the cells it occupies
    target: tuple[Cell3, ...]
    at_rest: bool
    supported: bool
    in_place: bool

    def as_dict(self) -> dict:
        return {"position_error_mm": round(self.position_error, 3), "yaw_error_deg": round(self.yaw_error, 3),
                "cells": [list(c) for c in self.cells], "target": [list(c) for c in self.target],
                "at_rest": self.at_rest, "supported": self.supported, "in_place": self.in_place}


@dataclass(frozen=True)
class Score:
    parts: dict[str, PartScore]
    verified: bool
    reasons: tuple[str, ...]

    def as_dict(self) -> dict:
        return {"verified": self.verified, "parts": {k: v.as_dict() for k, v in self.parts.items()},
                "reasons": list(self.reasons)}


def _grid(world: World, name: str, target: Target) -> tuple[list[Cell3], float, float]:
    """Cells a part occupies, its worst cube offset (mm) and its yaw error (degrees)."""
    p = world.parts[name]
    pose = world.part_pose(name)
    inv = target.origin.inverse()
    c = target.cube
    cells, worst = [], 0.0
    px, py = (target.pads or {}).get(name, (0.0, 0.0))
    for (i, j, k) in p.cells:
        w = (pose @ Transform.trans(p.cube * i, p.cube * j, p.cube * k)).position
        lx, ly, lz = inv.apply(w)
        lx, ly = lx - px, ly - py   # where the plan put it: its cells shifted by its pads
        cell = (int(round(lx / c)), int(round(ly / c)), int(round(lz / c - 0.5)))
        ideal = np.array([cell[0] * c, cell[1] * c, (cell[2] + 0.5) * c])
        worst = max(worst, float(np.linalg.norm(np.array([lx, ly, lz]) - ideal)))
        cells.append(cell)
    rel = (pose.yaw - target.origin.yaw + 45.0) % 90.0 - 45.0
    tilt = math.degrees(math.acos(max(-1.0, min(1.0, pose.matrix[2, 2])))) % 90.0
    return cells, worst, max(abs(rel), min(tilt, 90.0 - tilt))


#: A block of a stack is in place when its centre is within this of the centre of the one below, horizontally
#: (a quarter of chapter 5's 40 mm block: it rests flat and steady, well inside the thesis's blind stacking)
STACK_OFFSET_TOL = 10.0
#: ... and its yaw within this of the one below's, modulo 90° (a cube's faces)
STACK_YAW_TOL = 10.0


def score_stack(world: World, names: tuple[str, ...], cube: float) -> Score:
    """A stack of one-cube parts, bottom first (§5.3.2): each on the one below, offset and yaw from it.

    The bottom one must rest on the table; each other one directly on the one below (its bottom within
    2 mm of the other's top), at rest, supported, not held, within :data:`STACK_OFFSET_TOL` and
    :data:`STACK_YAW_TOL` of it.  ``position_error`` is the horizontal offset (mm) from the one below
    (0 for the bottom), ``yaw_error`` the yaw from it.
    """
    out: dict[str, PartScore] = {}
    reasons: list[str] = []
    below = None
    for level, name in enumerate(names):
        if name not in world.parts:
            reasons.append(f"{name}: no such part in the cell")
            continue
        p = world.parts[name]
        held = world.held == name
        rest = world.at_rest(name)
        others = [o for n, o in world.parts.items() if n != name and n != world.held]
        s = settle(p, others, world.surfaces) if not held else None
        supported = s is not None and s.stable and abs(s.z - p.z) < 0.5
        if below is None:
            off, yerr, on = 0.0, 0.0, abs(p.z - p.cube / 2.0) < 2.0
        else:
            off = math.hypot(p.x - below.x, p.y - below.y)
            yerr = abs((p.yaw - below.yaw + 45.0) % 90.0 - 45.0)
            on = abs((p.z - p.cube / 2.0) - (below.z + below.cube / 2.0)) < 2.0
        ok = on and off <= STACK_OFFSET_TOL and yerr <= STACK_YAW_TOL and rest and supported and not held
        out[name] = PartScore(name, off, yerr, ((0, 0, level),) if on else (), ((0, 0, level),), rest, supported, ok)
        if not ok:
            why = [w for w, bad in ((f"not on {'the table' if below is None else 'the one below'}", not on),
                                    (f"{off:.1f} mm off the one below", off > STACK_OFFSET_TOL),
                                    (f"turned {yerr:.1f} deg from the one below", yerr > STACK_YAW_TOL),
                                    ("not at rest", not rest), ("not supported", not supported), ("in the hand", held))
                   if bad]
            reasons.append(f"{name}: " + ", ".join(why))
        below = p
    return Score(out, not reasons and len(out) == len(names), tuple(reasons))


def score(world: World, target: Target) -> Score:
    """Score the world's assembly against *target* (see the module docstring for the rules)."""
    if target.stack is not None:
        return score_stack(world, target.stack, target.cube)
    names = sorted(target.parts) if target.parts is not None else sorted(world.parts)
    reasons: list[str] = []
    out: dict[str, PartScore] = {}
    occupied: dict[str, list[Cell3]] = {}
    for name in names:
        if name not in world.parts:
            reasons.append(f"{name}: no such part in the cell")
            continue
        cells, err, yerr = _grid(world, name, target)
        occupied[name] = cells
        held = world.held == name
        rest = world.at_rest(name)
        others = [o for n, o in world.parts.items() if n != name and n != world.held]
        supported = False
        if not held:
            s = settle(world.parts[name], others, world.surfaces)
            supported = s.stable and abs(s.z - world.parts[name].z) < 0.5
        want = tuple(sorted(target.parts[name])) if target.parts is not None else ()
        cells_ok = (set(cells) == set(want) and len(set(cells)) == len(cells)) if target.parts is not None else True
        ok = cells_ok and err <= POSITION_TOL and yerr <= YAW_TOL and rest and supported and not held
        out[name] = PartScore(name, err, yerr, tuple(sorted(cells)), want, rest, supported, ok)
    if target.parts is None and target.figure is not None:
        union = [c for cs in occupied.values() for c in cs]
        fig = sorted(target.figure)
        mins = [min(c[a] for c in union) for a in range(3)] if union else [0, 0, 0]
        fmins = [min(c[a] for c in fig) for a in range(3)]
        shift = tuple(fmins[a] - mins[a] for a in range(3))
        moved = {(c[0] + shift[0], c[1] + shift[1], c[2] + shift[2]) for c in union}
        if len(moved) != len(union) or moved != set(fig):
            reasons.append("the parts do not fill the figure")
        for name, ps in list(out.items()):
            inside = all((c[0] + shift[0], c[1] + shift[1], c[2] + shift[2]) in target.figure for c in ps.cells)
            if ps.in_place and not inside:
                out[name] = PartScore(**{**ps.__dict__, "in_place": False})
    for name, ps in out.items():
        if not ps.in_place:
            why = []
            if target.parts is not None and set(ps.cells) != set(ps.target):
                why.append("in the wrong cells")
            if ps.position_error > POSITION_TOL:
                why.append(f"{ps.position_error:.1f} mm off its cells")
            if ps.yaw_error > YAW_TOL:
                why.append(f"turned {ps.yaw_error:.1f} deg")
            if not ps.at_rest:
                why.append("not at rest")
            if not ps.supported:
                why.append("not supported")
            reasons.append(f"{name}: " + (", ".join(why) or "not in the figure"))
    verified = not reasons and bool(out)
    return Score(out, verified, tuple(reasons))
