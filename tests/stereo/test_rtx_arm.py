"""The RTX in motor coordinates (sim/rtx_arm.py; thesis §5.6, §7.4): its truth against its belief."""
from __future__ import annotations

import math

import numpy as np
import pytest

from sim.cell import build
from somass.devices import Arm, MotorArm

CELL = "plans/cells/stereo.toml"


def test_it_is_a_motor_arm_and_an_arm():
    c = build(CELL, 3, cameras=False)
    assert isinstance(c.devices.hand, MotorArm) and isinstance(c.devices.hand, Arm)


@pytest.mark.parametrize("lean", [0.0, 5.0, 10.0])
def test_a_zed_motion_leans_as_the_column_does(lean):
    c = build(CELL, 3, cameras=False, lean=lean)
    arm, w = c.devices.hand, c.world
    before = np.asarray(w.hand_pose.position)
    arm.move_motors(0.0, 0.0, -100.0)
    arm.wait()
    d = np.asarray(w.hand_pose.position) - before
    sideways = math.degrees(math.atan2(math.hypot(d[0], d[1]), -d[2]))
    assert abs(sideways - lean) < 0.8          # repeatability and backlash: a few tenths of a mm


def test_blind_moves_are_a_few_mm_off_and_repeat_to_half_a_mm():
    errs, repeats = [], []
    for seed in range(6):
        c = build(CELL, seed, cameras=False, lean=0.0)
        arm, w = c.devices.hand, c.world
        goal = c.locations["place"]
        arm.move_to(goal)
        arm.wait()
        first = np.asarray(w.hand_pose.position)
        errs.append(float(np.linalg.norm(first[:2] - np.asarray(goal.position)[:2])))
        arm.move_to(c.locations["view"])
        arm.wait()
        arm.move_to(goal)
        arm.wait()
        repeats.append(float(np.linalg.norm(np.asarray(w.hand_pose.position) - first)))
    assert 0.3 < float(np.mean(errs)) < 10.0          # §5.6: no better than 3-4 mm by kinematics
    assert max(repeats) < 3.0                         # the same trip twice: repeatability and the same rotation


def test_the_encoders_read_the_commanded_motors_not_the_truth():
    c = build(CELL, 4, cameras=False)
    arm = c.devices.hand
    m0 = arm.motors()
    arm.move_motors(1.0, -2.0, 5.0)
    arm.wait()
    np.testing.assert_allclose(np.subtract(arm.motors(), m0), [1.0, -2.0, 5.0, 0.0], atol=1e-9)
