"""The AdeptOne assembly robot, its gripper and SOMASS's sweeping edge (thesis §4.3, §5.6).

The Adept is precise: repeatability 0.025 mm and "very precisely calibrated"
(§5.5), so its accuracy error is a smooth field of a few tenths of a
millimetre over the work space.  Both are drawn per seed
(``sim.seeds.stream(seed, "adept")``).  ``here()`` reports what the
controller believes — the commanded pose — never the truth.

Motions are asynchronous (V+ forward processing, docs/architecture.md §5): ``move_to``
starts a straight-line motion at ``speed`` and returns; the arm is a world
actor, so the motion happens in :meth:`sim.world.World.advance`.

The arm is 5 DOF: x, y, z, yaw (joint 4) and a wrist pitch for side grasps.
A location with any roll is out of its reach and is refused.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.motion_profile import MotionProfile
from sim.owned import owned
from sim.world import World
from somass.geometry import Transform


@dataclass(frozen=True)
class AdeptErrors:
    """The arm's error model, drawn once per seed."""

    repeat_sd: float        #: mm, per axis, drawn afresh at the end of every motion
    amp: np.ndarray         #: (3, k) mm, amplitudes of the smooth accuracy field per axis
    freq: np.ndarray        #: (3, k, 3) rad/mm, its spatial frequencies
    phase: np.ndarray       #: (3, k) rad
    yaw_amp: float          #: degrees of joint-4 accuracy error

    @staticmethod
    def draw(rng: np.random.Generator, repeatability: float = 0.025, accuracy: float = 0.3) -> "AdeptErrors":
        k = 3
        amp = rng.uniform(0.2, 1.0, size=(3, k)) * accuracy / k * 1.5
        wavelength = rng.uniform(300.0, 1200.0, size=(3, k))
        direction = rng.normal(size=(3, k, 3))
        direction /= np.linalg.norm(direction, axis=2, keepdims=True)
        freq = direction * (2 * math.pi / wavelength)[..., None]
        phase = rng.uniform(0, 2 * math.pi, size=(3, k))
        return AdeptErrors(repeatability / 2.0, amp, freq, phase, float(rng.uniform(0.01, 0.05)))

    def accuracy(self, p: np.ndarray) -> np.ndarray:
        """The smooth position error (mm) at nominal position *p*."""
        return (self.amp * np.sin(self.freq @ p + self.phase)).sum(axis=1)


def decompose(loc: Transform) -> tuple[float, float, float, float, float]:
    """(x, y, z, yaw, pitch) of a location the 5-DOF arm can reach: ``TRANS:RZ(yaw):RY(pitch)``."""
    m = loc.matrix
    if abs(m[2, 1]) > 1e-6:
        raise ValueError(f"adept: {loc!r} needs a roll about the hand's x axis, which a 5-DOF arm cannot do")
    yaw = math.degrees(math.atan2(-m[0, 1], m[1, 1]))
    pitch = math.degrees(math.atan2(-m[2, 0], m[2, 2]))
    x, y, z = m[:3, 3]
    return float(x), float(y), float(z), yaw, pitch


def _pose(x, y, z, yaw, pitch) -> Transform:
    """``TRANS(x, y, z):RZ(yaw):RY(pitch)``, built in one go (it runs every physics step)."""
    cz, sz = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    cp, sp = math.cos(math.radians(pitch)), math.sin(math.radians(pitch))
    return owned(np.array([[cz * cp, -sz, cz * sp, x], [sz * cp, cz, sz * sp, y],
                           [-sp, 0.0, cp, z], [0.0, 0.0, 0.0, 1.0]]))


class AdeptArm(MotionProfile):
    """:class:`somass.devices.Arm` on the simulated world."""

    MAX_SPEED = 1000.0   #: mm/s
    MIN_Z = -60.0        #: the controller refuses commands further below the table (mm)
    BLOCK_CHECK_BELOW = 400.0  #: below this height a descent is watched for contact (mm)

    def __init__(self, world: World, rng: np.random.Generator, home: Transform | None = None,
                 speed: float = 200.0, errors: AdeptErrors | None = None):
        self.world = world
        self.rng = rng
        self.errors = errors or AdeptErrors.draw(rng)
        self._speed = speed
        home = home or Transform.xyz_rz(0.0, 300.0, 300.0, 0.0)
        self._init_profile(np.array(decompose(home), dtype=float))   # believed joint-space pose
        world.add_actor(self)
        self._apply()

    # --- Arm protocol -------------------------------------------------------
    @property
    def speed(self) -> float:
        return self._speed

    @speed.setter
    def speed(self, v: float) -> None:
        self._speed = float(min(self.MAX_SPEED, max(1.0, v)))

    def move_to(self, location: Transform) -> None:
        x, y, z, yaw, pitch = decompose(location)
        cur = self._pos
        # Joint 4 takes the short way round; the fingers are symmetric, a held part is not,
        # but the final pose is the same either way.
        yaw = cur[3] + ((yaw - cur[3] + 180.0) % 360.0 - 180.0)
        self._start(np.array([x, y, z, yaw, pitch]))

    def move(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> None:
        self._start(self._pos + np.array([dx, dy, dz, 0.0, 0.0]))

    def rotate(self, angle: float) -> None:
        self._start(self._pos + np.array([0.0, 0.0, 0.0, angle, 0.0]))

    def pitch(self, angle: float) -> None:
        t = self._pos.copy()
        t[4] = angle
        self._start(t)

    def here(self) -> Transform:
        x, y, z, yaw, pitch = self._pos
        return _pose(x, y, z, yaw, pitch)

    # --- motion -------------------------------------------------------------
    def _start(self, target: np.ndarray) -> None:
        if target[2] < self.MIN_Z:
            raise ValueError(f"adept: z = {target[2]:.1f} mm is below the table")
        if abs(target[4]) > 91.0:
            raise ValueError(f"adept: wrist pitch {target[4]:.1f} deg is beyond +-90")
        d = target - self._pos
        lin = float(np.linalg.norm(d[:3]))
        ang_speed = max(30.0, 0.9 * self._speed)
        dur = max(lin / self._speed, abs(d[3]) / ang_speed, abs(d[4]) / ang_speed)
        self._check_z = math.inf
        self._from, self._to = self._pos.copy(), target.astype(float)
        self._dur, self._t = dur, 0.0
        # What the world may expect of the pushers' speed (for its coarse steps).
        self.world.speed_hint = (lin + math.radians(abs(d[3]) + abs(d[4])) * 150.0) / dur if dur > 0 else 0.0
        self._off_from = self._off
        self._off_to = self.rng.normal(0.0, self.errors.repeat_sd, size=3)
        if dur == 0.0:
            self._pos = self._to.copy()
            self._off = self._off_to
            self._apply()

    def _apply(self) -> None:
        """Where the hand really is: belief plus accuracy plus repeatability error."""
        # as Python floats (the same doubles, the same operations): numpy's cost per scalar is
        # most of this, and it runs every physics step of a motion
        x, y, z, yaw, pitch = self._pos.tolist()
        p = np.array([x, y, z])
        ex, ey, ez = (self.errors.accuracy(p) + self._off).tolist()
        dyaw = self.errors.yaw_amp * math.sin(0.004 * x + 0.003 * y + 1.0)
        self.world.hand_pose = _pose(x + ex, y + ey, z + ez, yaw + dyaw, pitch)


class AdeptGripper:
    """:class:`somass.devices.Gripper`: the pneumatic parallel jaw (§4.3)."""

    def __init__(self, world: World, rng: np.random.Generator):
        self.world = world
        self._noise = float(rng.uniform(-0.05, 0.05))  # the finger sensor's offset (mm)

    def open(self) -> None:
        self.world.set_jaw(self.world.hand_geometry.open_width)

    def close(self) -> None:
        self.world.set_jaw(0.0)

    def wait(self) -> None:
        while self.world.jaw_moving:
            w = self.world
            left = abs(w.jaw_width - w.jaw_target) / (2 * w.hand_geometry.finger_speed)
            w.advance(max(left, w.physics.step))

    @property
    def holding(self) -> bool:
        return self.world.held is not None and self.world.jaw_stalled

    @property
    def width(self) -> float:
        return max(0.0, self.world.jaw_width + self._noise)


class SweepEdge:
    """:class:`somass.devices.Edge`: the straight wooden edge of ``zpatget`` (figure 4-6)."""

    def __init__(self, world: World):
        self.world = world
        self.length = world.edge_geometry.length
        self.thickness = world.edge_geometry.thickness  #: mm along the push (zpatget allows for it)

    def lower(self) -> None:
        self.world.edge_down = True

    def lift(self) -> None:
        self.world.edge_down = False

    @property
    def down(self) -> bool:
        return self.world.edge_down
