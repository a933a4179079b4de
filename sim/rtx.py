"""The RTX camera arm: a camera head that is not precise (thesis §4.5, §5.6).

The RTX (UMI Ltd.) carries the single camera of chapter 4 and tracks the
Adept's hand.  The thesis measured it (§5.6): "position repeatability 0.5 mm
at best ... typically it has accuracy within 2 mm with small rotations ...
with large rotations the inaccuracy can be as much as 10 mm ... a force of
100 gm will move the hand by 1 mm in the horizontal direction or 0.5 mm
vertically. We generally expect accuracy no better than within 3-4 mm".

The error model here, every parameter drawn per seed within the cell's
ranges (``[camera.rtx]``):

* **accuracy** ``a`` ∈ [2, 4] mm: a smooth, repeatable field over the arm's
  workspace (a calibration error: the same commanded place gives the same
  error), of magnitude exactly ``a``;
* **large rotations**: a motion turning the camera by θ adds an error of up to
  ``large − a`` mm in a random direction, growing with θ to the full amount at
  90° (so a landing is never worse than ``large`` plus the repeatability);
* **repeatability**: Gaussian, sd 0.5 mm per landing;
* **backlash** in pan and tilt: the true angle lags the commanded one by half
  the backlash in the direction of the last motion, so a reversal loses the
  whole backlash;
* **scale error** of the pan and tilt joints (a fraction of each angle);
* **compliance**: the camera's weight sags it by 0.5 mm per 100 g, and its
  inertia bends the arm by 1 mm per 100 g-force horizontally (0.5 vertically)
  while it accelerates.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from sim.head import Aim, Head, turn

G = 9.81  # m/s², to turn an inertial load into grams-force


@dataclass(frozen=True)
class RTXRanges:
    """The ranges the RTX's errors are drawn from (``[camera.rtx]`` of a cell)."""

    accuracy: tuple[float, float] = (2.0, 4.0)        # mm
    large: float = 10.0                               # mm, worst after a large rotation
    repeatability: float = 0.5                        # mm sd
    backlash: tuple[float, float] = (0.2, 0.6)        # degrees, per joint
    scale: float = 0.015                              # ± fraction of each pan/tilt angle
    mass: tuple[float, float] = (150.0, 300.0)        # g, the camera and its mount
    compliance: tuple[float, float] = (1.0, 0.5)      # mm per 100 g: horizontal, vertical
    speed: float = 150.0                              # mm/s
    rate: float = 45.0                                # degrees/s


@dataclass(frozen=True, eq=False)
class RTXErrors:
    """One RTX's errors, drawn once per seed."""

    accuracy: float
    large: float
    repeatability: float
    backlash_pan: float
    backlash_tilt: float
    scale_pan: float
    scale_tilt: float
    mass: float
    compliance_h: float
    compliance_v: float
    waves: np.ndarray      # 3×K×3 wave vectors (1/mm) of the accuracy field
    phases: np.ndarray     # 3×K

    @staticmethod
    def draw(rng: np.random.Generator, r: RTXRanges) -> "RTXErrors":
        k = 3
        return RTXErrors(
            accuracy=float(rng.uniform(*r.accuracy)),
            large=float(r.large),
            repeatability=float(r.repeatability),
            backlash_pan=float(rng.uniform(*r.backlash)),
            backlash_tilt=float(rng.uniform(*r.backlash)),
            scale_pan=float(rng.uniform(-r.scale, r.scale)),
            scale_tilt=float(rng.uniform(-r.scale, r.scale)),
            mass=float(rng.uniform(*r.mass)),
            compliance_h=float(r.compliance[0]),
            compliance_v=float(r.compliance[1]),
            waves=rng.normal(0.0, 1.0 / 300.0, (3, k, 3)),   # varies over ~ 30 cm of workspace
            phases=rng.uniform(0.0, 2.0 * math.pi, (3, k)),
        )

    def field(self, position) -> np.ndarray:
        """The repeatable accuracy error (mm) at a commanded *position*: magnitude exactly ``accuracy``."""
        p = np.asarray(position, dtype=float)
        u = np.sin(np.einsum("ckj,j->ck", self.waves, p) + self.phases).sum(axis=1)
        n = float(np.linalg.norm(u))
        if n < 1e-9:
            u, n = np.array([1.0, 0.0, 0.0]), 1.0
        return self.accuracy * u / n

    @property
    def sag(self) -> float:
        """How far the camera's weight pulls it down (mm)."""
        return self.compliance_v * self.mass / 100.0


class RTXHead(Head):
    """The RTX holding the camera: a :class:`somass.devices.CameraHead` with the errors of §5.6."""

    def __init__(self, world, start: Aim, errors: RTXErrors, rng: np.random.Generator, ranges: RTXRanges = RTXRanges()):
        super().__init__(world, start, ranges.speed, ranges.rate)
        self.errors = errors
        self._rng = rng
        self._dir_pan = 0.0
        self._dir_tilt = 0.0
        self.last_landing: dict[str, np.ndarray | float] = {}
        # the camera starts where the arm really is when told to be at start
        self._truth = self._from = self._to = self.land(start, start)

    def land(self, before: Aim, after: Aim) -> Aim:
        e = self.errors
        start = self._start
        dpan = (before.heading - after.heading + 180.0) % 360.0 - 180.0
        dtilt = after.pitch - before.pitch
        if abs(dpan) > 1e-9:
            self._dir_pan = math.copysign(1.0, dpan)
        if abs(dtilt) > 1e-9:
            self._dir_tilt = math.copysign(1.0, dtilt)
        pan = (start.heading - after.heading + 180.0) % 360.0 - 180.0
        tilt = after.pitch - start.pitch
        true_pan = pan * (1.0 + e.scale_pan) - 0.5 * e.backlash_pan * self._dir_pan
        true_tilt = tilt * (1.0 + e.scale_tilt) - 0.5 * e.backlash_tilt * self._dir_tilt
        field = e.field(after.position)
        big = (e.large - e.accuracy) * min(1.0, turn(before, after) / 90.0)
        u = self._rng.normal(0.0, 1.0, 3)
        rot = big * u / max(float(np.linalg.norm(u)), 1e-9)
        rep = self._rng.normal(0.0, e.repeatability, 3)
        sag = np.array([0.0, 0.0, -e.sag])
        self.last_landing = {"field": field, "rotation": rot, "repeat": rep, "sag": sag,
                             "pan": true_pan - pan, "tilt": true_tilt - tilt}
        pos = np.asarray(after.position) + field + rot + rep + sag
        return Aim(tuple(pos), start.heading - true_pan, start.pitch + true_tilt)

    def deflection(self, acceleration: np.ndarray) -> np.ndarray:
        e = self.errors
        grams = e.mass * acceleration / G                     # inertial load, grams-force per axis
        return -np.array([e.compliance_h, e.compliance_h, e.compliance_v]) * grams / 100.0
