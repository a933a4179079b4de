"""Chapter 5's blocks laid in a line anywhere in the working area (thesis §5.3.2, §5.5).

"Three blocks were laid in a line without touching each other.  Their
individual orientations were arbitrary and they were allowed to be anywhere
inside the region visible to both cameras" (§5.3.2); "the working area
(representing the uncertainty in the position of blocks) is 25×18 cm"
(§5.5).  A cell with a ``[line]`` table (``sim.cellfile.LineLayout``) has
its parts laid so, per seed, instead of disturbed around their nominal
places: the line's heading within ± ``heading`` of the x axis (across both
cameras' views, so the blocks keep one left-to-right order in both images,
which is what §5.4's matching relies on), neighbours ``spacing`` apart
centre to centre (more than a block's diagonal: never touching, whatever
their yaws), each block wholly inside ``area``, each at any yaw.  The first
part (sorted by name) is at the +x end: the cameras look from +y, so that is
image left in both.
"""
from __future__ import annotations

import math

import numpy as np

from sim import seeds
from sim.part import Part

#: Draws of the spacing and heading before the layout gives up (a spacing too long for the area is a
#: cell-file mistake, refused when the cell is read; this bound only ends an unlucky streak).
MAX_DRAWS = 100


def offsets(spacing: tuple[float, float], heading: float) -> np.ndarray:
    """The parts' (x, y) offsets from the line's middle, +x end first, for two neighbour spacings."""
    a = math.radians(heading)
    u = np.array([math.cos(a), math.sin(a)])
    s1, s2 = spacing
    along = np.array([s1, 0.0, -s2])
    return (along - 0.5 * (s1 - s2))[:, None] * u[None, :]


def lay(spec, seed: int) -> dict[str, Part]:
    """The parts of a ``[line]`` cell as seed *seed* lays them (sizes within the tolerance, as elsewhere)."""
    line = spec.line
    names = sorted(spec.parts)
    if len(names) != 3:
        raise ValueError(f"a [line] layout lays three blocks, not {len(names)}")
    tol = seeds.stream(seed, "tolerance")
    rng = seeds.stream(seed, "layout")
    sizes = [spec.cube + float(tol.uniform(-spec.tolerance, spec.tolerance)) for _ in names]
    x0, x1, y0, y1 = line.area
    half = 0.5 * spec.cube
    for _ in range(MAX_DRAWS):
        heading = float(rng.uniform(-line.heading, line.heading))
        gaps = (float(rng.uniform(*line.spacing)), float(rng.uniform(*line.spacing)))
        off = offsets(gaps, heading)
        lo = np.array([x0, y0]) + half - off.min(axis=0)
        hi = np.array([x1, y1]) - half - off.max(axis=0)
        if np.all(lo <= hi):
            break
    else:
        raise ValueError(f"{spec.path}: [line]: three blocks {line.spacing} mm apart do not fit in the area")
    mid = rng.uniform(lo, hi)
    parts = {}
    for name, o, s in zip(names, off, sizes):
        ps = spec.parts[name]
        yaw = float(rng.uniform(-line.yaw, line.yaw))
        x, y = (float(v) for v in mid + o)
        parts[name] = Part(name, ps.piece, s, ps.cubes, x=x, y=y, z=s / 2.0, yaw=ps.get[3] + yaw,
                           density=spec.physics.density)
    return parts
