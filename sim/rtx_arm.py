"""The RTX as the manipulator, driven in its own motor coordinates (thesis §5.3, §5.5, §5.6, §7.4).

Chapter 5 drives the RTX "in terms of joint angles": the software moves the
motors m = (m1, m2, m3) and the wrist, watches the hand in two cameras, and
never uses the arm's kinematics (§5.1, §5.6).  The RTX (UMI Ltd.) is a SCARA
on a vertical column:

* ``m1``: the shoulder angle (degrees, from the base's x axis),
* ``m2``: the elbow angle (degrees, relative to the upper arm),
* ``m3``: the zed, the carriage's height on the column (mm, the tool point
  above the table when the column is upright),
* the wrist yaw (degrees); the hand's yaw is m1 + m2 + wrist.

Its controller also offers Cartesian moves (``move_to``, ``move``, ``here``)
through its *nominal* kinematics: that is the blind baseline of §5.6 ("we
generally expect accuracy no better than within 3-4 mm").  The truth differs
from the nominal model by what is drawn per seed (``sim.seeds.stream(seed,
"arm/rtx")``) and per motion (``"arm/rtx-motion"``):

* **kinematic errors**: each link's length and each joint's zero within a few
  tenths of ``accuracy`` (the ``[rtx]`` table), so the blind error is a smooth,
  repeatable field of a few mm;
* **the lean** of the column: its axis leans from the true vertical by
  ``lean`` degrees (drawn within ``RTXArmRanges.lean``) towards an azimuth
  drawn uniformly, pivoting at the height the arm was set up at (the table
  top), so a zed motion of h also moves the hand h·sin(lean) sideways (§7.4
  assumes within about ±10°);
* **large rotations**: a motion turning the joints by θ adds an error of up
  to ``large − accuracy`` mm, growing with θ to the full amount at 90° (§5.6:
  "about 2 mm with small rotations ... as much as 10 mm" with large ones); its
  direction and share of the full amount are a smooth function of where the
  motion ends (drawn per seed), as the gears' play would be: the same trip
  ends the same way, to the repeatability;
* **repeatability**: a fresh Gaussian offset (sd ``repeatability``/2 per axis)
  at the end of every motion;
* **backlash** in the shoulder, elbow and zed: the true joint lags the
  commanded one by half the backlash in the direction of its last motion;
* **compliance**: a held part of mass M sags the hand 0.5 mm per 100 g and
  pushes it 1 mm per 100 g outwards from the column (§5.6).

The z axis is force limited as the Adept's is (``sim.motion_profile``): a descent stops
where the held part or a fingertip meets something, and the belief is then
where it stopped.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from sim.motion_profile import MotionProfile
from sim.world import World
from somass.geometry import Transform

G_PER_KG = 1000.0
#: Each kinematic error (link lengths, joint zeros at the 253 mm links, the column's foot) is drawn within
#: ± this share of ``accuracy``: with 3 mm, the blind grasps of ``somass experiment stereo-stack --blind``
#: land 3.6 mm off on average on seeds 0-19 (§5.6: "no better than within 3-4 mm"), set by that measurement.
KIN = 0.7


@dataclass(frozen=True)
class RTXGeometry:
    """The RTX's nominal kinematics: what its controller's Cartesian moves believe (UMI RTX manual figures)."""

    base: tuple[float, float] = (0.0, 0.0)   #: the column's axis on the table (mm)
    upper: float = 253.0                     #: shoulder to elbow (mm)
    fore: float = 253.0                      #: elbow to wrist axis (mm)
    zed: tuple[float, float] = (-20.0, 600.0)  #: the carriage's travel (mm): the tool point may go 20 mm below the top
    elbow: tuple[float, float] = (5.0, 170.0)  #: |m2| in this range: the arm folds no further, nor straightens fully


@dataclass(frozen=True)
class RTXArmRanges:
    """What the per-seed truth is drawn within (defaults from §5.6 and §7.4)."""

    large: float = 10.0                      #: mm, the worst error after a large rotation (§5.6)
    lean: tuple[float, float] = (0.0, 5.0)   #: degrees the column leans from vertical (§7.4: works within ±10°)
    backlash: tuple[float, float] = (0.03, 0.1)   #: degrees per joint (0.13–0.44 mm at the 253 mm links)
    zed_backlash: tuple[float, float] = (0.05, 0.2)  #: mm
    compliance: tuple[float, float] = (1.0, 0.5)  #: mm per 100 g: horizontal, vertical (§5.6)
    rate: float = 30.0                       #: degrees/s of the shoulder and elbow
    wrist_rate: float = 60.0                 #: degrees/s of the wrist


@dataclass(frozen=True, eq=False)
class RTXArmErrors:
    """One RTX's truth, drawn once per seed."""

    d_upper: float          #: mm added to the upper arm's length
    d_fore: float           #: mm added to the forearm's
    zero1: float            #: degrees added to the shoulder's zero
    zero2: float            #: degrees added to the elbow's
    zero_w: float           #: degrees added to the wrist's
    base: tuple[float, float]   #: mm, where the column really stands off the nominal base
    lean: float             #: degrees from vertical
    lean_azimuth: float     #: degrees, the direction it leans towards
    repeat_sd: float        #: mm per axis, per landing
    large: float            #: mm above accuracy after a 90° rotation
    backlash: tuple[float, float, float]   #: shoulder, elbow (degrees), zed (mm)
    compliance: tuple[float, float]
    waves: np.ndarray = None    #: 4x3 (1/degree or 1/mm): the large-rotation error's field over the motors
    phases: np.ndarray = None   #: 4

    def large_error(self, m, turn: float) -> np.ndarray:
        """The error (mm) a motion turning the joints by *turn* degrees leaves where it ends, at motors *m*."""
        f = np.sin(self.waves @ np.asarray(m[:3], dtype=float) + self.phases)
        u = f[:3] * np.array([1.0, 1.0, 0.5])
        n = float(np.linalg.norm(u))
        share = 0.5 * (1.0 + f[3])
        return (self.large * min(1.0, turn / 90.0) * share / n) * u if n > 1e-9 else np.zeros(3)

    @staticmethod
    def draw(rng: np.random.Generator, repeatability: float, accuracy: float, r: RTXArmRanges = RTXArmRanges(),
             lean: float | None = None) -> "RTXArmErrors":
        """Draw the errors; the kinematic ones scaled so the blind error is of the order of *accuracy* mm.

        *lean* fixes the lean's size (degrees) instead of drawing it (the ``--lean`` experiment).
        """
        a = float(accuracy)
        lean_deg = float(rng.uniform(*r.lean))
        az = float(rng.uniform(0.0, 360.0))
        return RTXArmErrors(
            d_upper=float(rng.uniform(-KIN, KIN) * a), d_fore=float(rng.uniform(-KIN, KIN) * a),
            zero1=float(math.degrees(rng.uniform(-KIN, KIN) * a / 253.0)),
            zero2=float(math.degrees(rng.uniform(-KIN, KIN) * a / 253.0)),
            zero_w=float(rng.uniform(-0.5, 0.5)),
            base=(float(rng.uniform(-KIN, KIN) * a), float(rng.uniform(-KIN, KIN) * a)),
            lean=lean_deg if lean is None else float(lean), lean_azimuth=az,
            repeat_sd=float(repeatability) / 2.0, large=max(0.0, r.large - a),
            backlash=(float(rng.uniform(*r.backlash)), float(rng.uniform(*r.backlash)),
                      float(rng.uniform(*r.zed_backlash))),
            compliance=r.compliance,
            waves=rng.normal(0.0, 1.0 / 20.0, (4, 3)) * np.array([1.0, 1.0, 0.1]),   # ~20° of joint, ~200 mm of zed
            phases=rng.uniform(0.0, 2.0 * math.pi, 4),
        )


def planar(base, upper: float, fore: float, m1: float, m2: float) -> np.ndarray:
    """The wrist axis on the table plane for shoulder *m1* and elbow *m2* (degrees)."""
    a1 = math.radians(m1)
    a12 = math.radians(m1 + m2)
    return np.array([base[0] + upper * math.cos(a1) + fore * math.cos(a12),
                     base[1] + upper * math.sin(a1) + fore * math.sin(a12)])


class RTXArm(MotionProfile):
    """The RTX manipulating: :class:`somass.devices.MotorArm` (and :class:`~somass.devices.Arm` by its kinematics)."""

    MIN_Z = -20.0
    BLOCK_CHECK_BELOW = 400.0  #: below this height a descent is watched for contact (mm)

    def __init__(self, world: World, rng: np.random.Generator, motion_rng: np.random.Generator,
                 home: Transform, errors: RTXArmErrors, speed: float = 100.0,
                 geometry: RTXGeometry = RTXGeometry(), ranges: RTXArmRanges = RTXArmRanges()):
        self.world = world
        self.geometry = geometry
        self.errors = errors
        self.ranges = ranges
        self._rng = motion_rng
        self._speed = float(speed)
        hx, hy, hz = home.position
        self._init_profile(np.array(self._ik(hx, hy, hz, home.yaw, elbow_sign=1.0), dtype=float))   # m1, m2, m3, wrist
        self._dir = np.zeros(3)
        self._big = np.zeros(3)
        self.moves = 0           #: motions started (the experiments count them)
        world.add_actor(self)
        self._apply()

    # --- the motor interface (MotorArm) -------------------------------------
    def move_motors(self, dm1: float = 0.0, dm2: float = 0.0, dm3: float = 0.0) -> None:
        """Start a relative motion of the shoulder, elbow (degrees) and zed (mm)."""
        self._start(self._pos + np.array([dm1, dm2, dm3, 0.0], dtype=float))

    def motors(self) -> tuple[float, float, float, float]:
        """The commanded (m1, m2, m3, wrist): what the encoders read."""
        return tuple(float(v) for v in self._pos)

    def rotate(self, angle: float) -> None:
        """Start a relative rotation of the wrist (degrees)."""
        self._start(self._pos + np.array([0.0, 0.0, 0.0, float(angle)]))

    # --- the controller's Cartesian moves, by its nominal kinematics (Arm) ---
    @property
    def speed(self) -> float:
        return self._speed

    @speed.setter
    def speed(self, v: float) -> None:
        self._speed = float(min(500.0, max(1.0, v)))

    def move_to(self, location: Transform) -> None:
        m = location.matrix
        if abs(m[2, 0]) > 1e-6 or abs(m[2, 1]) > 1e-6:
            raise ValueError(f"rtx: {location!r} tilts the hand; the RTX's wrist here turns about the vertical only")
        x, y, z = location.position
        self._start(np.array(self._ik(x, y, z, location.yaw), dtype=float))

    def move(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> None:
        h = self.here()
        x, y, z = h.position
        self._start(np.array(self._ik(x + dx, y + dy, z + dz, h.yaw), dtype=float))

    def pitch(self, angle: float) -> None:
        if abs(angle) > 1e-9:
            raise ValueError("rtx: the hand is held fingers down here; it has no wrist pitch to side-grasp with")

    def here(self) -> Transform:
        g = self.geometry
        m1, m2, m3, w = self._pos
        x, y = planar(g.base, g.upper, g.fore, m1, m2)
        return Transform.xyz_rz(float(x), float(y), float(m3), float(m1 + m2 + w))

    def _ik(self, x: float, y: float, z: float, yaw: float, elbow_sign: float | None = None):
        g = self.geometry
        px, py = x - g.base[0], y - g.base[1]
        r2 = px * px + py * py
        c2 = (r2 - g.upper ** 2 - g.fore ** 2) / (2.0 * g.upper * g.fore)
        if not -1.0 <= c2 <= 1.0:
            raise ValueError(f"rtx: ({x:.0f}, {y:.0f}) is out of the arm's reach "
                             f"({math.sqrt(r2):.0f} mm from the column, at most {g.upper + g.fore:.0f})")
        sign = elbow_sign if elbow_sign is not None else (1.0 if self._pos[1] >= 0 else -1.0)
        m2 = sign * math.degrees(math.acos(c2))
        a2 = math.radians(m2)
        m1 = math.degrees(math.atan2(py, px) - math.atan2(g.fore * math.sin(a2), g.upper + g.fore * math.cos(a2)))
        w = yaw - m1 - m2
        if elbow_sign is None:     # the wrist takes the short way round
            cur = self._pos[3]
            w = cur + ((w - cur + 180.0) % 360.0 - 180.0)
        return m1, m2, z, w

    # --- motion ------------------------------------------------------------
    def _start(self, target: np.ndarray) -> None:
        g, r = self.geometry, self.ranges
        if not g.zed[0] <= target[2] <= g.zed[1]:
            raise ValueError(f"rtx: zed {target[2]:.1f} mm is beyond its travel {g.zed[0]:g}..{g.zed[1]:g}")
        if not g.elbow[0] <= abs(target[1]) <= g.elbow[1]:
            raise ValueError(f"rtx: elbow {target[1]:.1f} deg is beyond its range ±{g.elbow[0]:g}..{g.elbow[1]:g}")
        d = target - self._pos
        dur = max(abs(d[0]) / r.rate, abs(d[1]) / r.rate, abs(d[2]) / self._speed, abs(d[3]) / r.wrist_rate)
        for i in range(3):
            if abs(d[i]) > 1e-9:
                self._dir[i] = math.copysign(1.0, d[i])
        self._check_z = math.inf
        self._from, self._to = self._pos.copy(), target.astype(float)
        self._dur, self._t = dur, 0.0
        self.moves += 1
        reach = 0.5 * (self.geometry.upper + self.geometry.fore)
        self.world.speed_hint = (math.radians(abs(d[0]) + abs(d[1])) * reach + abs(d[2])) / dur if dur > 0 else 0.0
        e = self.errors
        turn = abs(d[0]) + abs(d[1])
        # a small motion keeps most of what the last large one left (the play stays taken up); a large one
        # replaces it with its own
        keep = 1.0 - min(1.0, turn / 90.0)
        self._big = keep * self._big + e.large_error(target, turn)
        self._off_from = self._off
        self._off_to = self._rng.normal(0.0, e.repeat_sd, 3) + self._big
        if dur == 0.0:
            self._pos = self._to.copy()
            self._off = self._off_to
            self._apply()

    # --- the truth ---------------------------------------------------------
    def true_pose(self, m: np.ndarray) -> Transform:
        """Where the tool point really is for motors *m* (no per-motion offset)."""
        e, g = self.errors, self.geometry
        b = e.backlash
        m1 = m[0] + e.zero1 - 0.5 * b[0] * self._dir[0]
        m2 = m[1] + e.zero2 - 0.5 * b[1] * self._dir[1]
        zed = m[2] - 0.5 * b[2] * self._dir[2]
        base = (g.base[0] + e.base[0], g.base[1] + e.base[1])
        xy = planar(base, g.upper + e.d_upper, g.fore + e.d_fore, m1, m2)
        lean, az = math.radians(e.lean), math.radians(e.lean_azimuth)
        # the column leans about its foot at the table: the carriage rides up a tilted axis
        p = np.array([xy[0] + zed * math.sin(lean) * math.cos(az), xy[1] + zed * math.sin(lean) * math.sin(az),
                      zed * math.cos(lean)])
        yaw = m1 + m2 + m[3] + e.zero_w
        return Transform.xyz_rz(float(p[0]), float(p[1]), float(p[2]), float(yaw))

    def _sag(self, at: np.ndarray) -> np.ndarray:
        held = self.world.held
        if held is None:
            return np.zeros(3)
        grams = self.world.parts[held].mass * G_PER_KG
        h, v = self.errors.compliance
        out = at[:2] - np.asarray(self.geometry.base)
        n = float(np.linalg.norm(out))
        radial = out / n if n > 1e-9 else np.zeros(2)
        return np.array([*(h * grams / 100.0 * radial), -v * grams / 100.0])

    def _apply(self) -> None:
        t = self.true_pose(self._pos)
        p = np.asarray(t.position) + self._off
        p = p + self._sag(p)
        self.world.hand_pose = Transform.xyz_rz(float(p[0]), float(p[1]), float(p[2]), t.yaw)
