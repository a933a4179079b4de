"""The mobile stereo head of chapter 6 (thesis §6.2, §6.4, figure 6-3).

"The camera head consists of two small colour CCD cameras ... mounted with a
fixed base line of 18 cm and verged to a distance 38 cm ahead" (§6.2), carried
by the AdeptOne, so it is precise where the RTX is not.  Its motions (§6.4,
figure 6-3) are six: left, right, up, down, zoom in, zoom out.  Left, right,
up and down keep the fixation point: the head swings round the point its
cameras verge on, staying the verge distance from it ("a somewhat elliptical
path when it moves around the objects"); in and out move along the line of
sight, carrying the fixation point with it (the vergence is fixed).

The head's aim is that of its centre (midway between the optical centres);
each camera sits half the baseline to the side, turned in so the two lines of
sight cross the verge distance ahead.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from sim.head import Aim, Head
from somass.geometry import Transform


@dataclass(frozen=True)
class StereoGeometry:
    """The head's fixed geometry and its carrier's precision."""

    baseline: float = 180.0      # mm
    verge: float = 380.0         # mm ahead, where the lines of sight cross
    accuracy: float = 0.2        # mm: the Adept carrying it (§4.1.1: tenths of a mm)
    speed: float = 300.0         # mm/s
    rate: float = 90.0           # degrees/s


class StereoHead(Head):
    """A :class:`somass.devices.CameraHead` with two verged cameras on a precise arm."""

    def __init__(self, world, start: Aim, geometry: StereoGeometry, rng: np.random.Generator):
        super().__init__(world, start, geometry.speed, geometry.rate)
        self.geometry = geometry
        self._rng = rng

    @property
    def fixation(self) -> np.ndarray:
        """The (believed) point the cameras verge on."""
        return np.asarray(self.belief.position) + self.geometry.verge * self.belief.sight

    def move(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> None:
        """Left/right (dx), up/down (dy, image-down positive) round the fixation point; in/out (dz) along the sight."""
        b = self.belief
        f = self.fixation
        aim = b.along(float(dx), float(dy), 0.0)
        if dx or dy:
            p = np.asarray(aim.position)
            d = f - p
            p = f - self.geometry.verge * d / np.linalg.norm(d)   # back on the sphere round f
            aim = Aim.towards(p, f)
        if dz:
            aim = aim.along(0.0, 0.0, float(dz))
        self._command(aim)

    def land(self, before: Aim, after: Aim) -> Aim:
        e = self._rng.normal(0.0, self.geometry.accuracy / math.sqrt(3.0), 3)
        return replace(after, position=tuple(np.asarray(after.position) + e))

    def eye(self, side: str, aim: Aim | None = None) -> Transform:
        """The camera-to-world pose of the ``"left"`` or ``"right"`` camera (truth unless *aim* is given)."""
        if side not in ("left", "right"):
            raise ValueError(f"a stereo head has a left and a right camera, not {side!r}")
        a = self.truth if aim is None else aim
        g = self.geometry
        s = -1.0 if side == "left" else 1.0
        toe = math.degrees(math.atan2(g.baseline / 2.0, g.verge))
        # camera y is image-down, so a rotation about it by +toe turns the sight to the right
        return a.pose() @ Transform.trans(s * g.baseline / 2.0, 0.0, 0.0) @ Transform.ry(-s * toe)
