"""Geometry shared by the software and the cell: reals and transformations.

This is not a language concept: plans, behavioural modules, the planner and
the simulated cell all speak in these values, so they live apart from
``somass/lang/`` and ``sim/`` may import them (docs/architecture.md).

A *transformation* is a rigid motion in SE(3), lengths in millimetres and
angles in degrees, as VAL-II locations are.  Plans compose them with ``:``
(``b7.put:RZ(-90):RZ(0)``), which is the matrix product taken left to right:
``a:b`` is *a* followed by *b* expressed in *a*'s frame, as in VAL-II.

Transformations are immutable value objects: the matrix is stored read-only,
so a module handed a location can never change the caller's copy except by
writing a by-reference parameter (thesis §7.3).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

Real = float


def _readonly(m: np.ndarray) -> np.ndarray:
    m = np.array(m, dtype=float, copy=True)
    m.setflags(write=False)
    return m


@dataclass(frozen=True, eq=False)
class Transform:
    """A homogeneous 4×4 rigid transformation (mm, degrees)."""

    matrix: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        m = np.asarray(self.matrix, dtype=float)
        if m.shape != (4, 4):
            raise ValueError(f"a transformation is 4x4, not {m.shape}")
        object.__setattr__(self, "matrix", _readonly(m))

    # --- constructors -----------------------------------------------------
    @staticmethod
    def identity() -> "Transform":
        """``NULL`` in a plan: the identity transformation."""
        return Transform(np.eye(4))

    @staticmethod
    def trans(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> "Transform":
        """``TRANS(x, y, z)``: a pure translation in mm."""
        m = np.eye(4)
        m[:3, 3] = (x, y, z)
        return Transform(m)

    @staticmethod
    def _rot(axis: int, deg: float) -> "Transform":
        c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        m = np.eye(4)
        m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
        return Transform(m)

    @staticmethod
    def rx(deg: float) -> "Transform":
        """``RX(a)``: rotation by *a* degrees about x (right-handed)."""
        return Transform._rot(0, deg)

    @staticmethod
    def ry(deg: float) -> "Transform":
        """``RY(a)``: rotation by *a* degrees about y (right-handed)."""
        return Transform._rot(1, deg)

    @staticmethod
    def rz(deg: float) -> "Transform":
        """``RZ(a)``: rotation by *a* degrees about z (right-handed)."""
        return Transform._rot(2, deg)

    @staticmethod
    def xyz_rz(x: float, y: float, z: float, yaw: float = 0.0) -> "Transform":
        """A location as a cell file writes it: position in mm and yaw in degrees."""
        return Transform.trans(x, y, z) @ Transform.rz(yaw)

    # --- algebra ----------------------------------------------------------
    def __matmul__(self, other: "Transform") -> "Transform":
        """Composition: ``a @ b`` is the plan's ``a:b``."""
        if not isinstance(other, Transform):
            return NotImplemented
        return Transform(self.matrix @ other.matrix)

    compose = __matmul__

    def inverse(self) -> "Transform":
        r = self.matrix[:3, :3]
        t = self.matrix[:3, 3]
        m = np.eye(4)
        m[:3, :3] = r.T
        m[:3, 3] = -r.T @ t
        return Transform(m)

    def shift(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> "Transform":
        """``SHIFT(loc, dx, dy, dz)``: move the position in the base frame, keep the rotation (V+)."""
        m = np.array(self.matrix)
        m[:3, 3] += (dx, dy, dz)
        return Transform(m)

    def apply(self, point) -> np.ndarray:
        """Map a 3-vector (mm) through this transformation."""
        p = np.asarray(point, dtype=float)
        return self.matrix[:3, :3] @ p + self.matrix[:3, 3]

    # --- views --------------------------------------------------------------
    @property
    def position(self) -> tuple[float, float, float]:
        x, y, z = self.matrix[:3, 3]
        return (float(x), float(y), float(z))

    @property
    def yaw(self) -> float:
        """Rotation about the vertical in degrees, (-180, 180]: what a SCARA's joint 4 sees."""
        return math.degrees(math.atan2(self.matrix[1, 0], self.matrix[0, 0]))

    def isclose(self, other: "Transform", tol: float = 1e-9) -> bool:
        return bool(np.allclose(self.matrix, other.matrix, atol=tol))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Transform) and bool(np.array_equal(self.matrix, other.matrix))

    def __hash__(self) -> int:
        return hash(self.matrix.tobytes())

    def __repr__(self) -> str:
        x, y, z = self.position
        return f"Transform(x={x:.3f}, y={y:.3f}, z={z:.3f}, yaw={self.yaw:.3f})"


Value = float | Transform
