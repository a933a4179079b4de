"""Fake devices for chapter 5's modules on a cell with no simulator (thesis §5.2, §5.3.1).

A clock that only counts, an arm whose three motors are numbers (the tests' fake cameras draw the hand where
``F m`` puts it), and a gripper that does nothing.  The arm refuses ``here()``: a stereo module knows its motors
only, never where the hand is (§5.2: the hand is controlled in the motors' space through J).
"""
from __future__ import annotations

import numpy as np


class FakeClock:
    now = 0.0

    def sleep(self, dt):
        self.now += dt


class FakeArm:
    """Three motors (m1, m2 degrees, m3 mm); the *stuck* ones stop moving after the first three moves
    (calibration's), so a servo on them cannot converge."""

    def __init__(self):
        self.m = np.zeros(3)
        self.moving = False
        self.stuck: tuple[int, ...] = ()
        self.calls = 0

    def move_motors(self, dm1=0.0, dm2=0.0, dm3=0.0):
        self.calls += 1
        dm = np.array([dm1, dm2, dm3], dtype=float)
        if self.calls > 3:
            dm[list(self.stuck)] = 0.0
        self.m = self.m + dm

    def rotate(self, angle):
        pass

    def motors(self):
        return (*self.m, 0.0)

    def wait(self):
        pass

    def here(self):
        raise AssertionError("a stereo module must not ask where the hand is")


class FakeGripper:
    holding = False
    width = 60.0

    def open(self):
        pass

    def close(self):
        pass

    def wait(self):
        pass
