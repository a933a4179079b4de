"""A part of the cell: a set of equal cubes, in one of its 24 orientations (docs/architecture.md §6).

The SOMASS parts are the seven Soma-4 pieces made of 30 mm hardwood cubes
(thesis §4.1.1, §4.3); chapter 5's toy blocks are single 40 mm cubes.  Both
are "a set of integer cells times a cube size", so that is the whole model.

2.5D: the part's cells are already rotated into one of the 24 axis-aligned
orientations (an integer rotation applied to the piece's cells); its pose on
the table is continuous x, y and yaw, and the height z of cell (0, 0, 0)'s
centre, which comes from whatever supports it (``sim.support``).

Each part has its own cube size: the dimensional error of a hand-made wooden
part, which the planner's padding gap must absorb (§4.1.2, figure 4-3).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from somass.geometry import Transform

Cell3 = tuple[int, int, int]


def _rotations() -> tuple[np.ndarray, ...]:
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1, -1), repeat=3):
            m = np.zeros((3, 3), dtype=int)
            for row, (col, sg) in enumerate(zip(perm, signs)):
                m[row, col] = sg
            if round(np.linalg.det(m)) == 1:
                out.append(m)
    return tuple(out)


#: The 24 proper rotations that map the cube grid onto itself.
ROTATIONS: tuple[np.ndarray, ...] = _rotations()


def rotate_cells(cells, q: np.ndarray) -> tuple[Cell3, ...]:
    """The cells after the integer rotation *q* (3×3)."""
    return tuple(tuple(int(v) for v in q @ np.asarray(c)) for c in cells)


def split_rotation(m: np.ndarray) -> tuple[np.ndarray, float, float]:
    """Write a (nearly) axis-aligned rotation *m* as ``RZ(yaw) @ Q``.

    Returns ``(Q, yaw_deg, tilt_deg)``: *Q* one of :data:`ROTATIONS`, *yaw* the
    rotation about the vertical, and *tilt* how far the best fit is from an
    exact axis-aligned orientation (a part released from a tilted wrist).
    """
    m = np.asarray(m, dtype=float)[:3, :3]
    best = None
    for q in ROTATIONS:
        r = m @ q.T  # should be a pure rotation about z
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, r[2, 2]))))
        if best is None or tilt < best[2] - 1e-9:
            best = (q, math.degrees(math.atan2(r[1, 0], r[0, 0])), tilt)
    assert best is not None
    return best


@dataclass
class Part:
    """A rigid part: its oriented cells, its true cube size and its pose.

    The pose is the truth and belongs to the world; modules never see it.
    ``x``, ``y``, ``yaw`` are mirrored from the pymunk body while the part
    lies in the space; ``z`` is the height of cell (0, 0, 0)'s centre.
    """

    name: str
    piece: str
    cube: float
    cells: tuple[Cell3, ...]
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    yaw: float = 0.0
    density: float = 0.7e-6  #: kg/mm³ (hardwood, 0.7 g/cm³)

    @property
    def mass(self) -> float:
        return self.density * self.cube ** 3 * len(self.cells)

    @property
    def pose(self) -> Transform:
        return Transform.xyz_rz(self.x, self.y, self.z, self.yaw)

    def cube_centres(self) -> np.ndarray:
        """World centres of the cubes (n×3, mm), in the order of :attr:`cells`."""
        local = np.asarray(self.cells, dtype=float) * self.cube
        c, s = math.cos(math.radians(self.yaw)), math.sin(math.radians(self.yaw))
        r = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        return local @ r.T + np.array([self.x, self.y, self.z])

    def centre_of_mass(self) -> np.ndarray:
        return self.cube_centres().mean(axis=0)

    @property
    def bottom(self) -> float:
        return self.z + self.cube * (min(c[2] for c in self.cells) - 0.5)

    @property
    def top(self) -> float:
        return self.z + self.cube * (max(c[2] for c in self.cells) + 0.5)

    def footprint(self, index: int) -> np.ndarray:
        """The four corners (4×2) of cube *index*'s footprint on the table plane."""
        cx, cy, _ = self.cube_centres()[index]
        h = self.cube / 2.0
        c, s = math.cos(math.radians(self.yaw)), math.sin(math.radians(self.yaw))
        corners = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
        r = np.array([[c, -s], [s, c]])
        return corners @ r.T + np.array([cx, cy])

    def reorient(self, q: np.ndarray) -> None:
        """Apply the integer rotation *q* to the cells (the pose's frame stays)."""
        self.cells = rotate_cells(self.cells, q)
