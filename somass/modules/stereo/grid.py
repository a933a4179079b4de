"""``calibrate-grid``: Domingo's stored matrices, made by a calibration pass over a grid (thesis §5.7).

"He calibrated and stored a number of calibration matrices over the working
area and used grid co-ordinates to index them.  The interpolation of these
matrices then is used to guide a hand to any location in that area ...  the
robot hand is moved, by approximating its inverse kinematics, to a grid
point" (§5.7).  The pass visits every node of a regular grid (the arm's
controller takes the hand there by its own kinematics, ``hand-move-to-place``),
in a snake order so that each step is one grid spacing, finds the fingertips
there and runs ``calibrate``; the matrices and the number of moves the pass
made are a :class:`~somass.modules.stereo.jacobian.JacobianGrid`, which
``pick-using`` takes as its strategy (:class:`~somass.modules.stereo.jacobian.Grid`).

The thesis's grid is 5 cm over the RTX's 25×50×35 cm volume, 6×11×8 = 528
matrices; most of that volume is out of both cameras' view here (and the
hand must be seen to be calibrated), so the grid covers the working area the
hand travels over, at the heights it servos at, with the same 5 cm spacing.
The matrices are valid for one camera placement only (§9.2).
"""
from __future__ import annotations

import numpy as np

from somass.geometry import Transform
from somass.modules.stereo.design import FAMILY
from somass.modules.stereo.devices import motor_arm
from somass.modules.stereo.jacobian import JacobianGrid
from somass.modules.stereo.calibrate import calibration_moves
from somass.registry import ModuleFailure, behaviour, param

SPACING = 50.0      #: mm between grid nodes (§5.7: 5 cm kept Domingo's 10 % rule on the RTX)


def axes(lo, hi, spacing: float = SPACING) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The grid's x, y, z node coordinates from corner *lo* to corner *hi*, *spacing* apart (ends included)."""
    out = []
    for a, b in zip(lo, hi):
        n = max(1, int(round((b - a) / spacing)))
        out.append(np.linspace(a, b, n + 1) if b > a else np.array([float(a)]))
    return out[0], out[1], out[2]


def snake(shape) -> list[tuple[int, int, int]]:
    """Every node of a grid of *shape* in an order where each step changes one index by one."""
    nx, ny, nz = shape
    order = []
    for k in range(nz):
        js = range(ny) if k % 2 == 0 else range(ny - 1, -1, -1)
        for n, j in enumerate(js):
            flip = (k * ny + n) % 2 == 1
            for i in (range(nx - 1, -1, -1) if flip else range(nx)):
                order.append((i, j, k))
    return order


@behaviour(
    "calibrate-grid",
    objective="Store J at every node of a grid over the working volume: reach each node by the arm's own "
              "kinematics, find the hand, calibrate (§5.7).",
    params=(param("lo", "transform", "in", "the grid's lowest corner (x, y, z; the yaw the hand keeps)"),
            param("hi", "transform", "in", "the grid's highest corner"),
            param("grid", "handle", "out", "the stored matrices (a JacobianGrid handle)")),
    assumptions=("the hand is seen by both cameras at every node", "the cameras do not move afterwards (§9.2)",
                 "the arm's kinematics takes the hand to within a few mm of each node"),
    uses=("hand-move-to-place", "find-hand-stereo", "locate-hand-stereo", "calibrate"),
    failures=("a node's J is ill-conditioned or the hand is lost there",),
    requires=("hand-empty",), ensures=("J-valid",),
    knows=("size: the grid spacing, 5 cm (§5.7)", "location: the grid's corners"),
    senses=("stereo-cameras",), coupling=("closed-loop", "each node", "every node calibrated"),
    section="§5.7, §9.2", family=FAMILY,
)
def calibrate_grid(ctx, lo, hi, grid):
    arm = motor_arm(ctx, "calibrate-grid")
    a = axes(lo.position, hi.position)
    shape = tuple(len(x) for x in a)
    full = np.zeros(shape + (4, 3))
    cond = np.zeros(shape)
    made = 0
    hand, last_cal, last_m = None, None, None
    for i, j, k in snake(shape):
        node = Transform.xyz_rz(float(a[0][i]), float(a[1][j]), float(a[2][k]), lo.yaw)
        ctx.call("hand-move-to-place", node)
        made += 1
        m = np.asarray(arm.motors()[:3], dtype=float)
        try:
            if hand is None or last_cal is None:
                hand = ctx.call("find-hand-stereo")
            else:
                hand = ctx.call("locate-hand-stereo", hand, last_cal.full @ (m - last_m))
            cal, hand = ctx.call("calibrate", hand)
        except ModuleFailure as exc:
            raise ModuleFailure("calibrate-grid", f"at node ({i}, {j}, {k}) {node.position}: {exc}") from None
        made += calibration_moves(cal)
        full[i, j, k], cond[i, j, k] = cal.full, cal.condition
        last_cal, last_m = cal, np.asarray(arm.motors()[:3], dtype=float)
    grid.set(JacobianGrid(a, full, cond, made))
