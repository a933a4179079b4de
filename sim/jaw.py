"""The pneumatic jaw: closing, the squeeze that stalls it, grasping and letting go (docs/architecture.md).

The fingers move at ``HandGeometry.finger_speed`` towards the jaw's target.
Closing on a cube, both fingers press on it; the jaw stalls when they squeeze
it (:data:`SQUEEZE`), the cube snaps square and centred between them (the
snap of thesis §4.1.3), and from then on it rides with the hand.  Opening lets
go: the part takes the orientation the wrist gave it and drops onto its
support (:mod:`sim.settle`).

This is a mixin of :class:`sim.world.World`: the state it keeps is declared
below and made by :meth:`Jaw._init_jaw`.
"""
from __future__ import annotations

import math

import numpy as np
import pymunk

from sim.config import HandGeometry, Physics
from sim.event import Event
from sim.part import Part, split_rotation
from somass.geometry import Transform

#: Penetration of both fingers together (mm) at which the closing jaw squeezes a part and stalls.
SQUEEZE = 0.5
#: Depth (mm) each finger must press into a part before the pair counts as squeezing it.
FINGER_PRESS = 0.02


class Jaw:
    """The fingers' opening, the squeeze, and the part the hand holds."""

    parts: dict[str, Part]
    physics: Physics
    hand_geometry: HandGeometry
    hand_pose: Transform
    events: list[Event]
    jaw_width: float
    jaw_target: float
    jaw_stalled: bool
    held: str | None
    _grasp: Transform | None
    _bodies: dict[str, pymunk.Body]
    _fingers: list  # sim.pushers._Pusher, the two fingers

    def _init_jaw(self) -> None:
        self.jaw_width = self.hand_geometry.open_width
        self.jaw_target = self.hand_geometry.open_width
        self.jaw_stalled = False
        self.held = None
        self._grasp = None

    def set_jaw(self, target: float) -> None:
        """Start the fingers towards opening *target* (mm).  Opening lets go of a held part."""
        target = max(0.0, min(self.hand_geometry.open_width, float(target)))
        if target > self.jaw_width + 1e-9:
            self.jaw_stalled = False
            if self.held is not None:
                self.release()
        elif target < self.jaw_width - 1e-9 and self.held is None:
            self.jaw_stalled = False
        self.jaw_target = target

    @property
    def jaw_moving(self) -> bool:
        return not self.jaw_stalled and abs(self.jaw_width - self.jaw_target) > 1e-9

    def _jaw_step(self, dt: float) -> None:
        if self.jaw_stalled:
            return
        d = self.jaw_target - self.jaw_width
        stepd = 2.0 * self.hand_geometry.finger_speed * dt
        self.jaw_width = self.jaw_target if abs(d) <= stepd else self.jaw_width + math.copysign(stepd, d)

    def _check_pinch(self) -> None:
        if self.jaw_stalled or self.held is not None or self.jaw_target >= self.jaw_width:
            return
        # The pneumatic jaw stalls when it squeezes: both fingers pressing on the same
        # part and, between them, pressing into it (pymunk lets one finger sink in
        # while the other holds the part, so the depths are added).
        depth = [self._finger_depths(f.body) for f in self._fingers]
        both = {b for b in depth[0] if b in depth[1] and depth[0][b] > FINGER_PRESS and depth[1][b] > FINGER_PRESS
                and depth[0][b] + depth[1][b] > SQUEEZE}
        for name, body in sorted(self._bodies.items()):
            if body in both:
                self._square_up(name)
                self.jaw_stalled = True
                self.grasp(name)
                return

    @staticmethod
    def _finger_depths(finger: pymunk.Body) -> dict[pymunk.Body, float]:
        """How deep (mm) *finger* presses into each body it touches."""
        d: dict[pymunk.Body, float] = {}

        def seen(arb: pymunk.Arbiter) -> None:
            pts = arb.contact_point_set.points
            if pts:
                other = arb.shapes[1].body if arb.shapes[0].body is finger else arb.shapes[0].body
                d[other] = max(d.get(other, 0.0), -min(pt.distance for pt in pts))

        finger.each_arbiter(seen)
        return d

    def _pinched_cube(self, p: Part) -> int | None:
        """The index of *p*'s cube the fingers squeeze: the nearest to the hand on the fingers' level."""
        hx, hy, _ = self.hand_pose.position
        mask = self._fingers[0].shape.filter.mask
        centres = p.cube_centres()
        best = None
        for idx, (i, j, k) in enumerate(p.cells):
            lvl = int(math.floor((p.z + p.cube * k) / self.physics.level))
            if not (mask >> lvl) & 1:
                continue
            d = math.hypot(centres[idx, 0] - hx, centres[idx, 1] - hy)
            if best is None or d < best[0]:
                best = (d, idx)
        return None if best is None else best[1]

    def _square_up(self, name: str) -> None:
        """A squeezed cube sits square and in the middle of the jaws (the snap, §4.1.3).

        Both fingers press on it, so it turns until a face lies flat on each
        finger and it is centred between them; the jaw then reads its width.
        The step-sized overshoot of the kinematic fingers is taken back.
        """
        p = self.parts[name]
        idx = self._pinched_cube(p)
        if idx is None:
            return
        hx, hy, hz = self.hand_pose.position
        hyaw = self.hand_pose.yaw
        centres = p.cube_centres()
        rel = (p.yaw - hyaw + 45.0) % 90.0 - 45.0
        # Turn about the pinched cube's centre to square it with the fingers.
        cx, cy = centres[idx, 0], centres[idx, 1]
        c, s = math.cos(math.radians(-rel)), math.sin(math.radians(-rel))
        ox, oy = p.x - cx, p.y - cy
        p.x, p.y = cx + c * ox - s * oy, cy + s * ox + c * oy
        p.yaw -= rel
        # Centre it along the jaw axis (the hand's y).
        ja = math.radians(hyaw)
        jy = np.array([-math.sin(ja), math.cos(ja)])
        off = float((np.array([cx, cy]) - np.array([hx, hy])) @ jy)
        p.x -= off * jy[0]
        p.y -= off * jy[1]
        self.jaw_width = p.cube

    def grasp(self, name: str) -> None:
        """The jaw has closed on *name*: from now on it rides with the hand."""
        p = self.parts[name]
        self._remove_body(name)
        self.held = name
        self._grasp = self.hand_pose.inverse() @ p.pose
        self.events.append(Event(self.now, "grasp", name, tuple(p.pose.position)))
        self._resettle_all(cause="support removed")

    def held_pose(self) -> Transform | None:
        if self.held is None or self._grasp is None:
            return None
        return self.hand_pose @ self._grasp

    def release(self) -> None:
        """Let go: the part takes the orientation the wrist gave it and drops onto its support."""
        if self.held is None:
            return
        name, pose = self.held, self.held_pose()
        assert pose is not None
        self.held, self._grasp = None, None
        p = self.parts[name]
        q, yaw, tilt = split_rotation(pose.matrix)
        p.reorient(q)
        p.x, p.y, p.z = pose.position
        p.yaw = yaw
        self.events.append(Event(self.now, "release", name, tuple(pose.position),
                                 f"tilt {tilt:.1f} deg" if tilt > 1.0 else ""))
        self._drop(p, cause="released")
