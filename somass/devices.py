"""The devices a behavioural module may use (docs/architecture.md §2, §5; thesis §4.3, §6.2).

This file is the seam between the software and the cell.  ``sim/`` implements
these protocols; a real cell could too.  A module learns about the world only
through them and through the parameters a plan passes it: there is no camera
pose, no calibration and no ground truth on this side (thesis §3.3, criteria 1
and 2).

Time (docs/architecture.md §5): motion commands *start* a motion and return at once, like
V+ forward processing; ``moving`` and ``wait()`` tell when it ends.  Reading a
sensor advances the cell's clock by the sensor's period and lets the physics
catch up, so "move the hand while the camera follows it" is a plain loop.

Frames and units: lengths in mm, angles in degrees.  Locations are
:class:`~somass.geometry.Transform` in the assembly robot's base frame
(x, y on the table, z up, the table top at z = 0).
"""
from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Iterable, Mapping, Protocol, runtime_checkable

import numpy as np

from somass.geometry import Transform


@runtime_checkable
class Clock(Protocol):
    """Simulated (or real) time in seconds."""

    @property
    def now(self) -> float: ...

    def sleep(self, dt: float) -> None:
        """Let *dt* seconds pass (the world moves meanwhile)."""


@runtime_checkable
class Arm(Protocol):
    """The assembly robot (an AdeptOne: SCARA plus a wrist pitch, 5 DOF).

    A location's yaw is joint 4 (rotation about the vertical); the wrist pitch
    turns the gripper for side grasps (``RY(±90)`` in a location).  The tool
    point is midway between the fingertips.  The z axis is force-limited: a
    descent is stopped when the held part (or the fingers) meet something
    solid, and ``moving`` then turns False early (SOMASS's ``drop`` put-down,
    docs/module-arguments.md).
    """

    speed: float  #: mm/s for translations (degrees/s scale with it)

    def move_to(self, location: Transform) -> None:
        """Start a straight-line motion of the tool point to *location* (base frame)."""

    def move(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> None:
        """Start a relative translation in the base frame (mm)."""

    def rotate(self, angle: float) -> None:
        """Start a relative rotation of the hand about the vertical (degrees)."""

    def pitch(self, angle: float) -> None:
        """Start a motion of the wrist pitch to *angle* degrees (0 = fingers down; ±90 = side grasp)."""

    def stop(self) -> None:
        """Stop where it is now."""

    @property
    def moving(self) -> bool: ...

    def wait(self) -> None:
        """Let time pass until the current motion has ended."""

    def here(self) -> Transform:
        """Where the controller believes the tool point is (not the truth)."""


@runtime_checkable
class MotorArm(Protocol):
    """A manipulator driven in its own motor coordinates (chapter 5's RTX, §5.2, §5.3).

    ``m = (m1, m2, m3)`` are whatever its three positioning motors are (the
    RTX's shoulder, elbow and zed); ``m3`` is the one meant to move the hand
    up (increasing) and down (§7.4 assumes it within about ±10° of vertical).  Nothing on
    this side knows how motor space maps to the world: a module learns that
    from the cameras (``calibrate``).  Such an arm is usually an
    :class:`Arm` too, its controller's Cartesian moves going through its own
    (imprecise) kinematics.
    """

    def move_motors(self, dm1: float = 0.0, dm2: float = 0.0, dm3: float = 0.0) -> None:
        """Start a relative motion of the three positioning motors (their own units)."""

    def rotate(self, angle: float) -> None:
        """Start a relative rotation of the wrist about the hand's axis (degrees)."""

    def motors(self) -> tuple[float, float, float, float]:
        """What the encoders read: (m1, m2, m3, wrist)."""

    @property
    def moving(self) -> bool: ...

    def wait(self) -> None:
        """Let time pass until the current motion has ended."""


@runtime_checkable
class Gripper(Protocol):
    """The Adept's pneumatic parallel gripper (white fingertips, black hand, §4.3)."""

    def open(self) -> None:
        """Start opening the fingers fully."""

    def close(self) -> None:
        """Start closing the fingers; a cube between them is pushed to the middle of the jaws (the snap, §4.1.3)."""

    def wait(self) -> None:
        """Let time pass until the fingers stop."""

    @property
    def holding(self) -> bool:
        """What the finger sensor says: closed on something rather than on nothing."""

    @property
    def width(self) -> float:
        """The finger opening the sensor reads (mm)."""


@runtime_checkable
class Edge(Protocol):
    """The straight wooden edge SOMASS sweeps parts with (``zpatget``, figure 4-6).

    It hangs from the hand, its length along the hand's x axis (so the hand's
    yaw sets the edge's direction), lower than one cube, and when lowered it
    pushes the bottom layer of parts lying on the table as the hand moves
    (docs/module-arguments.md, ``zpatget``).
    """

    length: float     #: mm, along the hand's y axis
    thickness: float  #: mm, along the hand's x axis: the pushing direction (``zpatget`` stops this far short of a face)

    def lower(self) -> None:
        """Lower the edge to the table (it then sweeps when the hand moves)."""

    def lift(self) -> None:
        """Lift the edge clear of the parts."""

    @property
    def down(self) -> bool: ...


@runtime_checkable
class CameraHead(Protocol):
    """A robot carrying a camera (the RTX, §4.5) or the stereo head (§6.2)."""

    def rotate(self, pan: float, tilt: float) -> None:
        """Start a relative rotation of the camera (degrees)."""

    def move_to(self, name: str) -> None:
        """Start a motion to one of the head's own named locations (e.g. ``"home"``)."""

    def move(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> None:
        """Start a translation along the camera's own axes (x right, y down, z along the line of sight; mm)."""

    def zoom(self, d: float) -> None:
        """Start a motion of *d* mm along the line of sight."""

    @property
    def pan(self) -> float:
        """The pan angle the head believes it is at (degrees), relative to where it started."""

    @property
    def tilt(self) -> float:
        """The tilt angle the head believes it is at (degrees), relative to where it started."""

    @property
    def moving(self) -> bool: ...

    def wait(self) -> None: ...

    def stop(self) -> None:
        """Stop where it is now (a motion watched by a module, §6.7: start it, sense, until the condition, stop)."""


@runtime_checkable
class Camera(Protocol):
    """A camera: frames are numpy arrays, x to the right and y down."""

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) in pixels."""

    @property
    def period(self) -> float:
        """Seconds a full frame grab advances the clock."""

    def grab(self, window: tuple[int, int, int, int] | None = None, colour: bool = False) -> np.ndarray:
        """Take a picture, or only the window (x, y, w, h) of one, which is cheaper.

        Grey frames are ``uint8`` H×W; colour frames are ``uint8`` H×W×3 in BGR order.
        """


@dataclass(frozen=True)
class HandShape:
    """The nominal geometry of the manipulator's hand, as the cell file's ``[hand]`` gives it (§4.3).

    Modules built for this hand read its size from here, not from constants
    of their own: where the fingertip centres are (the jaw opening plus
    ``finger_thickness`` apart), how tall the white tips are (the tool point
    is at their middle), how wide they are.  Nominal values only: the real
    hand may differ, as a real one would.
    """

    open_width: float = 60.0       #: mm between the inner faces of the open jaw
    finger_thickness: float = 8.0  #: mm, along the jaw's closing axis
    finger_width: float = 20.0     #: mm, across it (the white tip's width along the hand's x axis)
    tip_length: float = 16.0       #: mm, the white fingertip's height, centred on the tool point


class MissingDevice(LookupError):
    """A module asked the cell for a device it does not have.

    The message names the cell, the kind of device and the name asked for,
    and lists what the cell has, e.g. ``the cell 'reach' has no camera 'eye'
    (it has: left, right)``.  It is a bad-cell error for the plan's author
    (the cell does not suit the module), not a bug of the module.
    """

    def __init__(self, cell: str, kind: str, name: str | None, have: Iterable[str] = (), detail: str | None = None):
        self.cell, self.kind, self.name = cell, kind, name
        self.have = tuple(sorted(have))
        what = f"{kind} {name!r}" if name is not None else f"{kind}"
        if detail is None:
            detail = f"it has: {', '.join(self.have)}" if self.have else "it has none"
        super().__init__(f"the cell {cell!r} has no {what} ({detail})")


_NO_DEVICES: Mapping[str, Any] = MappingProxyType({})


@dataclass(frozen=True, init=False)
class Cell:
    """The named devices of a work cell and the plan's nominal locations (docs/architecture.md §5; thesis §4.3, §5.1, §6.2).

    Devices, by role and by name:

    * ``hand`` (:class:`Arm`), ``gripper`` and ``edge`` (optional): the
      manipulator, whichever robot it is (the Adept in chapter 4, the RTX in
      chapters 5 and 6);
    * ``heads``: the robots carrying cameras, by name (``"rtx"``, ``"stereo"``);
    * ``cameras``: every camera, by name, carried or fixed (``"eye"``,
      ``"left"``, ``"right"``);
    * ``carriers``: camera name → the name of the head that carries it (a
      fixed camera has no entry);
    * ``primary``: the camera a single-camera module uses when it names none
      (chapter 4's "the camera", on the RTX), or None.

    A module should reach devices through :class:`somass.context.Context`'s
    accessors (``ctx.camera()``, ``ctx.head_of()`` …), which raise
    :class:`MissingDevice` by name when the cell lacks one.

    ``locations`` seeds the plan's symbol table (``b1.get`` … ``b7.get``,
    ``centre``, ``table``); ``constants`` holds the cell's nominal numbers
    (``cube``, ``gap``, ``drop``); ``hand_shape`` the hand's nominal size.
    These are the *nominal* values a planner or a programmer would know,
    never where things really are.

    For the transition from the single-rig cell, the keywords ``head``,
    ``camera``, ``left`` and ``right`` are still accepted (a carried camera
    ``camera`` = ``"eye"`` on head ``"rtx"``, and the stereo head's two
    cameras on head ``"stereo"``), and read back as properties.
    """

    clock: Clock
    hand: Arm
    gripper: Gripper
    edge: Edge | None
    heads: Mapping[str, CameraHead]
    cameras: Mapping[str, Camera]
    carriers: Mapping[str, str]
    primary: str | None
    name: str
    hand_shape: HandShape
    locations: Mapping[str, Transform]
    constants: Mapping[str, float]

    def __init__(self, clock: Clock, hand: Arm, gripper: Gripper, edge: Edge | None = None, *,
                 heads: Mapping[str, CameraHead] | None = None, cameras: Mapping[str, Camera] | None = None,
                 carriers: Mapping[str, str] | None = None, primary: str | None = None, name: str = "cell",
                 hand_shape: HandShape | None = None,
                 locations: Mapping[str, Transform] | None = None, constants: Mapping[str, float] | None = None):
        heads_d = dict(heads or {})
        cams_d = dict(cameras or {})
        carry_d = dict(carriers or {})
        for cam, carrier in carry_d.items():
            if cam not in cams_d:
                raise ValueError(f"carriers names a camera {cam!r} the cell does not have")
        if primary is not None and primary not in cams_d:
            raise ValueError(f"the primary camera {primary!r} is not one of the cell's cameras")
        set_ = object.__setattr__
        set_(self, "clock", clock)
        set_(self, "hand", hand)
        set_(self, "gripper", gripper)
        set_(self, "edge", edge)
        set_(self, "heads", MappingProxyType(heads_d))
        set_(self, "cameras", MappingProxyType(cams_d))
        set_(self, "carriers", MappingProxyType(carry_d))
        set_(self, "primary", primary)
        set_(self, "name", name)
        set_(self, "hand_shape", hand_shape if hand_shape is not None else HandShape())
        set_(self, "locations", locations if locations is not None else {})
        set_(self, "constants", constants if constants is not None else {})

    # --- look-ups that name what is missing ---------------------------------
    def camera_named(self, name: str | None = None) -> Camera:
        """The camera *name*, or the primary camera when *name* is None; :class:`MissingDevice` if none."""
        key = self.primary if name is None else name
        if key is None or key not in self.cameras:
            raise MissingDevice(self.name, "camera" if name is not None else "primary camera", name, self.cameras)
        return self.cameras[key]

    def head_named(self, name: str) -> CameraHead:
        """The camera head *name*; :class:`MissingDevice` if the cell has none by that name."""
        if name not in self.heads:
            raise MissingDevice(self.name, "camera head", name, self.heads)
        return self.heads[name]

    def carrier_of(self, camera: str | None = None) -> CameraHead:
        """The head carrying camera *camera* (the primary when None); :class:`MissingDevice` if it is fixed."""
        key = self.primary if camera is None else camera
        self.camera_named(key)
        head = self.carriers.get(key) if key is not None else None
        if head is None or head not in self.heads:
            heads = ", ".join(sorted(self.heads)) or "none"
            raise MissingDevice(self.name, f"head carrying the camera {key!r}", None, self.heads,
                                detail=f"that camera is fixed; its heads: {heads}")
        return self.heads[head]
