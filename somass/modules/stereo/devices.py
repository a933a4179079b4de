"""The devices chapter 5's modules use: the RTX in motor coordinates and the two fixed cameras (§5.3)."""
from __future__ import annotations

import numpy as np

from somass.devices import MissingDevice, MotorArm
from somass.modules.stereo.design import CAMERAS
from somass.registry import ModuleFailure


def motor_arm(ctx, module: str) -> MotorArm:
    """The manipulator, which must be driven in motor coordinates; fails by name otherwise."""
    arm = ctx.hand()
    if not isinstance(arm, MotorArm):
        raise MissingDevice(ctx.cell.name, "manipulator driven in motor coordinates", None,
                            detail=f"{module} moves the hand's motors (m1, m2, m3) and this cell's arm has none")
    return arm


def frames(ctx) -> dict[str, np.ndarray]:
    """A colour frame from each camera (both grabs advance the clock)."""
    return {c: ctx.camera(c).grab(colour=True) for c in CAMERAS}


def failing(module: str):
    """A ModuleFailure constructor for *module*."""
    return lambda msg: ModuleFailure(module, msg)
