"""Chapter 5's blocks: in a line, not touching, at any yaw, anywhere in the 25 × 18 cm area (thesis §5.3.2, §5.5).

``sim/block_line.py`` lays them per seed from the stereo cell's ``[line]``;
a bad ``[line]`` is refused naming the field.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from sim.cell import make_parts
from sim.cellfile import CellError, load, parse
from somass.data import lookup

CELL = str(lookup("cell", "stereo"))
SEEDS = range(0, 300, 7)


def parts(seed):
    spec = load(CELL)
    return spec, make_parts(spec, seed)


@pytest.mark.parametrize("seed", SEEDS)
def test_the_blocks_lie_in_a_line_apart_inside_the_area(seed):
    spec, ps = parts(seed)
    x0, x1, y0, y1 = spec.line.area
    b = [ps[n] for n in ("b1", "b2", "b3")]
    for p in b:
        half = spec.cube / 2.0      # the nominal block (each is within the tolerance of it)
        assert x0 + half - 1e-9 <= p.x <= x1 - half + 1e-9 and y0 + half - 1e-9 <= p.y <= y1 - half + 1e-9
    lo, hi = spec.line.spacing
    for a, c in zip(b, b[1:]):
        d = math.hypot(a.x - c.x, a.y - c.y)
        assert lo - 1e-9 <= d <= hi + 1e-9 and d > a.cube * math.sqrt(2.0)     # never touching, at any yaw
        assert a.x > c.x                                                        # b1 at +x: image left
        heading = math.degrees(math.atan2(a.y - c.y, a.x - c.x))
        assert abs(heading) <= spec.line.heading + 1e-9
    # one straight line: the middle block on the line through the outer two
    u = np.array([b[0].x - b[2].x, b[0].y - b[2].y])
    v = np.array([b[1].x - b[2].x, b[1].y - b[2].y])
    assert abs(u[0] * v[1] - u[1] * v[0]) / np.linalg.norm(u) < 1e-6


def test_the_layout_covers_the_area_and_the_yaws_over_seeds():
    spec, _ = parts(0)
    xs, ys, yaws = [], [], []
    for s in range(200):
        _, ps = parts(s)
        xs += [p.x for p in ps.values()]
        ys += [p.y for p in ps.values()]
        yaws += [p.yaw for p in ps.values()]
    x0, x1, y0, y1 = spec.line.area
    assert max(ys) - min(ys) > 0.8 * (y1 - y0 - spec.cube)      # anywhere in depth, not a 5 cm band
    assert max(xs) - min(xs) > 0.9 * (x1 - x0 - spec.cube)
    assert max(yaws) - min(yaws) > 80.0                          # any yaw (a cube's faces repeat every 90°)


def test_the_same_seed_lays_the_same_blocks():
    _, a = parts(11)
    _, b = parts(11)
    assert [(p.x, p.y, p.yaw) for p in a.values()] == [(p.x, p.y, p.yaw) for p in b.values()]


@pytest.mark.parametrize("line, field", [
    ("spacing = [50.0, 60.0]", "line.spacing"),          # closer than a diagonal: may touch
    ("spacing = [120.0, 130.0]", "line.spacing"),        # three do not fit in 25 cm
    ("area = [125.0, -125.0, 260.0, 440.0]", "line.area"),
    ("heading = 60.0", "line.heading"),
])
def test_a_bad_line_is_refused_by_field(line, field):
    text = open(CELL).read()
    key = line.split(" =")[0]
    lines = text.splitlines()
    start = lines.index("[line]")
    for i in range(start + 1, len(lines)):
        if lines[i].startswith(key + " "):
            lines[i] = line
            break
    with pytest.raises(CellError) as e:
        parse("\n".join(lines), "stereo.toml")
    assert field in str(e.value) and "stereo.toml:" in str(e.value)
