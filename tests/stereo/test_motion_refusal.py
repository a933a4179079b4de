"""``hand-move-motors`` fails by name when the arm refuses a motion beyond a joint's range (thesis §7.4).

Diagnosis seed 301 (active cell): a servo step of ``pick`` asked the RTX's elbow for 213.9° (range 5-170°),
the controller refused with a ValueError, and the whole experiment stopped with a traceback.
"""
from __future__ import annotations

from types import SimpleNamespace

import pytest

from somass.modules.stereo.motion import hand_move_motors
from somass.registry import ModuleFailure


class RefusingArm:
    """A MotorArm whose controller refuses every target beyond the elbow's range, as sim/rtx_arm.py does."""

    moving = False

    def __init__(self, elbow: float):
        self.m = [0.0, elbow, 0.0, 0.0]

    def move_motors(self, dm1=0.0, dm2=0.0, dm3=0.0):
        if not 5.0 <= self.m[1] + dm2 <= 170.0:
            raise ValueError(f"rtx: elbow {self.m[1] + dm2:.1f} deg is beyond its range ±5..170")
        self.m[0] += dm1
        self.m[1] += dm2
        self.m[2] += dm3

    def rotate(self, angle):
        self.m[3] += angle

    def motors(self):
        return tuple(self.m)

    def wait(self):
        pass


@pytest.mark.parametrize("dm2, fails", [(10.0, False), (60.0, True), (-150.0, True)])
def test_a_refused_motion_is_a_module_failure_not_a_traceback(dm2, fails):
    arm = RefusingArm(150.0)
    ctx = SimpleNamespace(hand=lambda: arm)
    if fails:
        with pytest.raises(ModuleFailure, match="hand-move-motors: the arm refuses the motion: rtx: elbow"):
            hand_move_motors(ctx, 0.0, dm2, 0.0)
        assert arm.m[1] == 150.0                         # nothing moved
    else:
        hand_move_motors(ctx, 0.0, dm2, 0.0)
        assert arm.m[1] == 160.0
