"""A simulated arm's motion in progress: interpolation and the force-limited descent (thesis §4.3, §5.6).

Both arms (:mod:`sim.adept`, :mod:`sim.rtx_arm`) move the same way: a
command starts a straight-line motion in the arm's own coordinates and
returns (V+ forward processing, docs/architecture.md §5); the world then
advances the motion as an actor, moving the believed pose and the motion's
error offset together from where they were to where they are going.  The z
axis is force limited: a descent stops where the held part or a fingertip
meets something, and the belief is then where it stopped.

This is a mixin of both arms: the state it keeps is declared below and made
by :meth:`MotionProfile._init_profile`.  The arm supplies ``world``,
``BLOCK_CHECK_BELOW`` (the height below which a descent is watched, mm, with
z the pose's third coordinate) and ``_apply()`` (put the hand where the
believed pose and offset say it is); it starts motions itself, setting
``_from``, ``_to``, ``_dur``, ``_t``, ``_off_from``, ``_off_to`` and
``_check_z``.
"""
from __future__ import annotations

import math

import numpy as np

#: The share of the last measured clearance the hand may descend before the clearance is measured
#: again: the world is asked only every so often on a descent, never late (nothing moves up to meet
#: the hand, so the clearance can only shrink by the hand's own travel).
RECHECK_SHARE = 0.7
#: mm subtracted from that travel, so a hand about to touch is checked at every step.
RECHECK_MARGIN = 0.2


class MotionProfile:
    """The motion of an arm between two poses, advanced by :meth:`step`."""

    _pos: np.ndarray        #: the believed pose in the arm's own coordinates (what its encoders read)
    _from: np.ndarray       #: where the motion in progress started
    _to: np.ndarray         #: where it ends
    _dur: float             #: its duration (s)
    _t: float               #: how far into it the arm is (s)
    _off: np.ndarray        #: the truth's offset from the belief now (mm)
    _off_from: np.ndarray   #: the offset the motion started with
    _off_to: np.ndarray     #: the offset it ends with
    _check_z: float         #: the height at which the clearance below is measured again (mm)
    _seg: tuple | None      #: the motion's differences, kept (:meth:`_segment`)

    def _init_profile(self, pos: np.ndarray) -> None:
        """Rest at *pos* with no offset."""
        self._pos = pos
        self._from = pos.copy()
        self._to = pos.copy()
        self._dur = 0.0
        self._t = 0.0
        self._off = np.zeros(3)
        self._off_from = np.zeros(3)
        self._off_to = np.zeros(3)
        self._check_z = math.inf
        self._seg: tuple | None = None     # see _segment

    @property
    def moving(self) -> bool:
        return self._t < self._dur

    def wait(self) -> None:
        while self.moving:
            self.world.advance(max(self._dur - self._t, self.world.physics.step))

    def stop(self) -> None:
        self._from = self._to = self._pos.copy()
        self._dur = self._t = 0.0

    def step(self, dt: float) -> None:
        if self._t >= self._dur:
            self.world.speed_hint = 0.0
            return
        self._t = min(self._dur, self._t + dt)
        f = self._t / self._dur
        seg = self._segment()
        self._pos = self._from + f * seg[4]
        self._off = self._off_from + f * seg[5]
        self._apply()
        if seg[6]:
            z = float(self._pos[2])
            if z < self.BLOCK_CHECK_BELOW and z <= self._check_z:
                self._force_limit()

    def _segment(self) -> tuple:
        """The motion in progress's differences (to - from, for the pose and the offset) and whether it descends.

        Remembered for the four arrays it was made from (each motion, stop
        and force-limited halt binds new ones; none is changed in place), so
        a step does the one multiply and add per vector it has always done.
        """
        seg = self._seg
        if seg is not None and seg[0] is self._from and seg[1] is self._to and seg[2] is self._off_from \
                and seg[3] is self._off_to:
            return seg
        seg = self._seg = (self._from, self._to, self._off_from, self._off_to, self._to - self._from,
                           self._off_to - self._off_from, bool(self._to[2] < self._from[2]))
        return seg

    def _force_limit(self) -> None:
        """The z axis is force limited: a descending hand stops where the world stops it.

        The encoders then read where it stopped, so ``here()`` tells the
        truth about the height reached (the thesis's ``drop`` put-downs).
        The clearance is measured again only once the hand has come down
        most of the way to what it measured (nothing else moves up to meet it).
        """
        c = self.world.vertical_clearance()
        self._check_z = self._pos[2] - max(0.0, RECHECK_SHARE * c - RECHECK_MARGIN) if math.isfinite(c) else -math.inf
        if c < 0.0:
            self._pos[2] -= c
            self._from = self._to = self._pos.copy()
            self._dur = self._t = 0.0
            self._apply()
