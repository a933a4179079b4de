"""What plan56 (thesis figure 4-5) says about yaw signs, presentations and the chair (docs/planner.md).

plan56 is replayed with the default cell's presentations, reading every
``RZ(a)`` that turns the hand either as the shared Transform does
(right-handed about the base frame's up axis) or with the opposite sign (the
V+ reading, where a hand location's z axis points down, so ``RZ(a)`` turns
the hand clockwise seen from above).  The test pins down two facts:

* read right-handed, the regrasps of right, zed and fork2 (b7, b6, b3) pick up
  a cube the part does not have on the table;
* read the V+ way, every grasp and regrasp is possible and the seven parts
  tile plans/shapes/chair.shape in exactly one way (the heights, which plan56
  leaves to the modules, are searched), with plan56's ``y`` numbers −1.2 on
  the front row and 1.2, 1.3, 1.5 on the back row.
"""
from __future__ import annotations

import itertools
import re
from pathlib import Path

import numpy as np
import pytest

from somass.geometry import Transform
from somass.planner.cellfile import default_cell_path, load_planner_cell
from somass.planner.shape import load_shape

ROOT = Path(__file__).resolve().parents[1]


def _rot(expr: str, yaw_sign: int) -> np.ndarray:
    t = Transform.identity()
    for part in expr.split(":"):
        name, a = re.fullmatch(r"(RZ|RY)\((-?\d+)\)", part.strip()).groups()
        t = t @ (Transform.rz(yaw_sign * float(a)) if name == "RZ" else Transform.ry(float(a)))
    return np.rint(t.matrix[:3, :3]).astype(int)


def _apply(m, cells, d=(0, 0, 0)):
    return {tuple(int(v) for v in m @ np.array(c) + np.array(d)) for c in cells}


def _valid(state) -> bool:
    return all(c[2] <= 0 for c in state) and (0, 1, 0) not in state and (0, -1, 0) not in state


def replay(yaw_sign: int):
    """part -> (cells relative to the grasped cube as put, zpcalc x, y), or part -> error string."""
    cell = load_planner_cell(default_cell_path())
    text = (ROOT / "plans" / "plan56.txt").read_text()
    out, calc, held = {}, {}, None
    for line in text.splitlines():
        line = line.split(";")[0].strip()
        if m := re.fullmatch(r"CALL zpcalc\(centre, (b\d)\.put, (-?[\d.]+),(-?[\d.]+),.*", line):
            calc[m.group(1)] = (float(m.group(2)), float(m.group(3)))
        elif m := re.fullmatch(r"CALL (?:zget|zpick)\((b\d)\.get:(.+)\)", line):
            part = m.group(1)
            pres = cell.presentations[part]
            g = pres.grasped
            held = [part, _apply(_rot(m.group(2), yaw_sign).T, [(c[0] - g[0], c[1] - g[1], c[2] - g[2])
                                                                  for c in pres.cubes])]
            if not _valid(held[1]):
                out[part] = "cannot grasp"
        elif m := re.fullmatch(r"CALL zmanip\(table, ([^,]+),(-?\d+),(-?\d+),(\d+),([^,]+),(-?\d+),(-?\d+),(\d+)\)", line):
            g1, x1, y1, z1, g2, x2, y2, z2 = m.groups()
            rel = _apply(_rot(g1, yaw_sign), held[1])
            on_table = {(c[0] + int(x1), c[1] + int(y1), c[2] - min(q[2] for q in rel)) for c in rel}
            pick = (int(x2), int(y2), int(z2) - 1)
            if pick not in on_table:
                out.setdefault(held[0], "regrasps a cube the part does not have")
                continue
            held[1] = _apply(_rot(g2, yaw_sign).T, [(c[0] - pick[0], c[1] - pick[1], c[2] - pick[2]) for c in on_table])
            if not _valid(held[1]):
                out.setdefault(held[0], "impossible regrasp")
        elif m := re.fullmatch(r"CALL zput\((b\d)\.put:(.+)\)", line):
            part = m.group(1)
            if part not in out:
                out[part] = (_apply(_rot(m.group(2), yaw_sign), held[1]), *calc[part])
    return out


def test_right_handed_reading_breaks_three_regrasps():
    res = replay(+1)
    broken = sorted(p for p, r in res.items() if isinstance(r, str))
    assert broken == ["b3", "b6", "b7"]


def test_vplus_reading_builds_the_chair_in_one_way():
    res = replay(-1)
    assert all(not isinstance(r, str) for r in res.values()), res
    fig = {(c[0] - 1, c[1] - 1, c[2]) for c in load_shape(ROOT / "plans/shapes/chair.shape").cells}
    options = {}
    for part, (rel, x, y) in res.items():
        row = int(np.sign(y))          # -1.2 -> front row, 1.2 / 1.3 / 1.5 -> back row
        options[part] = [(z, frozenset((int(x) + q[0], row + q[1], z + q[2]) for q in rel)) for z in range(5)]
        options[part] = [o for o in options[part] if o[1] <= fig]
    tilings = [combo for combo in itertools.product(*options.values())
               if sum(len(c) for _, c in combo) == 27 and frozenset().union(*(c for _, c in combo)) == fig]
    assert len(tilings) == 1
    heights = {p: z + 1 for p, (z, _) in zip(options, tilings[0])}   # top face of the grasped cube
    assert heights == {"b4": 2, "b5": 2, "b7": 2, "b6": 3, "b3": 3, "b1": 5, "b2": 5}
