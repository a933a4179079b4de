"""The last servo's second look (thesis §5.3.2, §7.4: "until no movement", then the blind part).

On a fake, no simulator: ``hand-move-above-stereo`` with ``servo.verify``
looks again after its "no movement" instead of trusting the move a J made
elsewhere computed, and goes on until a look asks for less than
``servo.CHECK_PX``; without it, a move from a good look that J mispredicts
goes straight into the blind descent.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from somass.modules.stereo.calibrate import estimate
from somass.modules.stereo.jacobian import Once
from somass.modules.stereo.servo import CHECK_PX, SETTLE_LAST, hand_move_above_stereo
from somass.modules.stereo.views import StereoServo

A = np.array([[7.0, 6.0, -0.1], [10.0, 4.0, -0.2], [1.0, 0.1, -1.5], [-0.6, -0.9, -1.6]])


#: degrees (mm for m3): what a motor loses when it reverses (the RTX's backlash, §5.6, made large here)
BACKLASH = 0.6


class ServoWorld:
    """Just what hand-move-above-stereo asks of its context: a hand whose image is *truth* m, with backlash on
    every reversal of a motor, and a block that stays where it is."""

    def __init__(self, truth, block):
        self.truth, self.block = truth, np.asarray(block, float)
        self.m, self.sense = np.zeros(3), np.zeros(3)

    def hand(self):
        return None

    def call(self, name, *args):
        if name == "locate-hand-stereo":
            return SimpleNamespace(image=self.truth @ self.m)
        if name == "find-block-stereo":
            return self.block
        if name == "hand-move-motors":
            d = np.array(args, float)
            s = np.sign(d)
            lost = np.where((s != 0) & (self.sense != 0) & (s != self.sense), BACKLASH, 0.0)
            self.m = self.m + s * np.maximum(np.abs(d) - lost, 0.0)
            self.sense = np.where(s != 0, s, self.sense)
            return None
        raise AssertionError(name)


def servo_with(verify: bool, goal):
    world = ServoWorld(A, A @ np.asarray(goal, float))
    wrong = A.copy()
    wrong[:, 0] *= 0.7                              # J's m1 column 30 % short: every m1 step overshoots
    s = StereoServo(hand=None, cal=estimate(np.diag([2.0, 2.0, 12.0]), (wrong @ np.diag([2.0, 2.0, 12.0])).T),
                    jacobian=Once(), settle=SETTLE_LAST, verify=verify)
    hand_move_above_stereo(world, None, s)
    x = world.block - A @ world.m
    v = np.linalg.inv(A[:3]) @ x[:3]
    v[2] = 0.0
    return float(np.linalg.norm((A @ v)[:3])), s.moves


@pytest.mark.parametrize("goal", [(8.0, -5.0, -70.0), (-6.0, 4.0, -80.0), (5.0, 5.0, -60.0), (2.0, 2.0, -60.0)])
def test_the_last_servo_looks_again_instead_of_trusting_a_move(goal):
    left_unverified, moves_unverified = servo_with(False, goal)
    left, moves = servo_with(True, goal)
    assert left_unverified > CHECK_PX, left_unverified     # the last move lost its backlash: blind from there
    assert left < min(CHECK_PX, 0.5 * left_unverified) and moves > moves_unverified
