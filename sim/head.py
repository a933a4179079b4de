"""A camera head carried by a robot: asynchronous motions, belief versus truth (docs/architecture.md §5; thesis §4.5, §6.4).

A head is a *world actor*: a command starts a motion and returns at once (V+
forward processing); the world calls :meth:`Head.step` every physics step and
the head moves toward where its robot will really end up.  ``wait()`` lets
simulated time pass until it gets there; ``stop()`` interrupts it.

Two states are kept apart, as on the real cell:

* the **belief** (:class:`Aim`) is what the robot's controller thinks: the
  pan and tilt it reports (:attr:`pan`, :attr:`tilt`) come from it;
* the **truth** is where the camera really is: the belief passed through the
  robot's error model (:meth:`Head.land`), which the subclasses define (the
  RTX's millimetres and backlash, §5.6; the stereo head's Adept, §6.2).

Aims are camera-centred: the optical centre, the heading of the line of sight
(degrees anticlockwise from +x) and its pitch (degrees below horizontal);
there is no roll.  ``rotate(pan, tilt)``: positive pan turns the view to the
right (what is seen moves left in the image), positive tilt turns it down
(what is seen moves up).  ``move(dx, dy, dz)`` is along the camera's own axes:
x image-right, y image-down, z along the line of sight.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from sim.camera import look_at, sight
from somass.geometry import Transform

#: Pitch is kept short of the vertical, where heading is undefined.
PITCH_LIMIT = 89.0


@dataclass(frozen=True)
class Aim:
    """Where a head's camera is and where it looks (mm, degrees)."""

    position: tuple[float, float, float]
    heading: float
    pitch: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", tuple(float(v) for v in self.position))
        object.__setattr__(self, "pitch", float(min(max(self.pitch, -PITCH_LIMIT), PITCH_LIMIT)))
        object.__setattr__(self, "heading", float(self.heading))

    @staticmethod
    def towards(eye, target) -> "Aim":
        """The aim of a camera at *eye* looking at *target*."""
        d = np.asarray(target, dtype=float) - np.asarray(eye, dtype=float)
        heading = math.degrees(math.atan2(d[1], d[0]))
        pitch = math.degrees(math.atan2(-d[2], math.hypot(d[0], d[1])))
        return Aim(tuple(eye), heading, pitch)

    @property
    def sight(self) -> np.ndarray:
        return sight(self.heading, self.pitch)

    def pose(self) -> Transform:
        """Camera-to-world (OpenCV camera axes)."""
        p = np.asarray(self.position)
        return look_at(p, p + self.sight)

    def along(self, dx: float, dy: float, dz: float) -> "Aim":
        """This aim moved along its own camera axes (x right, y down, z forward)."""
        r = self.pose().matrix[:3, :3]
        return replace(self, position=tuple(np.asarray(self.position) + r @ np.array([dx, dy, dz], dtype=float)))

    def lerp(self, other: "Aim", t: float) -> "Aim":
        """The aim a fraction *t* of the way to *other* (the shorter way round in heading)."""
        p0, p1 = np.asarray(self.position), np.asarray(other.position)
        dh = (other.heading - self.heading + 180.0) % 360.0 - 180.0
        return Aim(tuple(p0 + (p1 - p0) * t), self.heading + dh * t, self.pitch + (other.pitch - self.pitch) * t)


def turn(a: Aim, b: Aim) -> float:
    """The rotation between two aims (degrees), heading and pitch together."""
    dh = (b.heading - a.heading + 180.0) % 360.0 - 180.0
    return math.hypot(dh, b.pitch - a.pitch)


class Head:
    """The motion machinery shared by the RTX head and the stereo head.

    Subclasses implement :meth:`land` (the truth a commanded belief ends at).
    ``speed`` is mm/s, ``rate`` degrees/s; a motion lasts as long as its
    slower part.
    """

    def __init__(self, world, start: Aim, speed: float, rate: float):
        self._world = world
        self._start = start
        self._belief = start
        self._bfrom = start
        self._truth = start
        self._from = start
        self._to = start
        self._duration = 0.0
        self._elapsed = 0.0
        self.speed = float(speed)
        self.rate = float(rate)
        self.locations: dict[str, Aim] = {"home": start}
        self.motions = 0

    # --- the error model (subclasses) --------------------------------------
    def land(self, before: Aim, after: Aim) -> Aim:
        """Where the camera really ends when the belief goes from *before* to *after*."""
        return after

    # --- CameraHead ---------------------------------------------------------
    def rotate(self, pan: float, tilt: float) -> None:
        b = self._belief
        self._command(replace(b, heading=b.heading - float(pan), pitch=b.pitch + float(tilt)))

    def move_to(self, name: str) -> None:
        try:
            aim = self.locations[name]
        except KeyError:
            known = ", ".join(sorted(self.locations))
            raise ValueError(f"the camera head has no location {name!r} (it knows {known})") from None
        self._command(aim)

    def move(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> None:
        self._command(self._belief.along(float(dx), float(dy), float(dz)))

    def zoom(self, d: float) -> None:
        self.move(0.0, 0.0, d)

    @property
    def pan(self) -> float:
        return (self._start.heading - self._belief.heading + 180.0) % 360.0 - 180.0

    @property
    def tilt(self) -> float:
        return self._belief.pitch - self._start.pitch

    @property
    def moving(self) -> bool:
        return self._elapsed < self._duration

    def stop(self) -> None:
        """Stop where the camera is now; the controller then believes it is where its commanded path had got to."""
        if not self.moving:
            return
        self._belief = self._belief_now()
        self._from = self._to = self._truth
        self._duration = self._elapsed = 0.0

    def _belief_now(self) -> Aim:
        """What the encoders read at this instant: the commanded path at the motion's progress."""
        if not self.moving:
            return self._belief
        t = self._elapsed / self._duration
        return self._bfrom.lerp(self._belief, t * t * (3.0 - 2.0 * t))

    def wait(self) -> None:
        while self.moving:
            self._world.advance(max(self._duration - self._elapsed, 1e-4))

    # --- sim-side extras (never part of the seam) ---------------------------
    def remember(self, name: str) -> None:
        """Name the current (believed) aim, so ``move_to(name)`` comes back to it."""
        self.locations[name] = self._belief

    @property
    def belief(self) -> Aim:
        return self._belief

    @property
    def truth(self) -> Aim:
        """Where the camera really is now (sim only: the renderer and the tests)."""
        return self._truth

    def step(self, dt: float) -> None:
        """World actor: advance the current motion by *dt* seconds."""
        if self._elapsed >= self._duration:
            return
        self._elapsed = min(self._elapsed + dt, self._duration)
        t = self._elapsed / self._duration
        s = t * t * (3.0 - 2.0 * t)            # smooth start and stop
        aim = self._from.lerp(self._to, s)
        if self._elapsed < self._duration:
            # the arm bends under the camera's inertia while it accelerates (its compliance, §5.6)
            acc = (np.asarray(self._to.position) - np.asarray(self._from.position)) * (6.0 - 12.0 * t) / self._duration ** 2
            bend = self.deflection(acc / 1000.0)
            if bend is not None:
                aim = replace(aim, position=tuple(np.asarray(aim.position) + bend))
        self._truth = aim

    def deflection(self, acceleration: np.ndarray) -> np.ndarray | None:
        """How far the camera is pushed (mm) while accelerating at *acceleration* (m/s², world); None if rigid."""
        return None

    def _command(self, aim: Aim) -> None:
        before = self._belief
        self._bfrom = self._belief_now()
        self._belief = aim
        self._from = self._truth
        self._to = self.land(before, aim)
        d = float(np.linalg.norm(np.asarray(self._to.position) - np.asarray(self._from.position)))
        self._duration = max(d / self.speed, turn(self._from, self._to) / self.rate)
        self._elapsed = 0.0
        self.motions += 1
        if self._duration <= 0.0:
            self._truth = self._to
