"""The devices a behavioural module may use (DESIGN §2, §5; thesis §4.3, §6.2).

This file is the seam between the software and the cell.  ``sim/`` implements
these protocols; a real cell could too.  A module learns about the world only
through them and through the parameters a plan passes it: there is no camera
pose, no calibration and no ground truth on this side (thesis §3.3, criteria 1
and 2).

Time (DESIGN §5): motion commands *start* a motion and return at once, like
V+ forward processing; ``moving`` and ``wait()`` tell when it ends.  Reading a
sensor advances the cell's clock by the sensor's period and lets the physics
catch up, so "move the hand while the camera follows it" is a plain loop.

Frames and units: lengths in mm, angles in degrees.  Locations are
:class:`~somass.geometry.Transform` in the assembly robot's base frame
(x, y on the table, z up, the table top at z = 0).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Protocol, runtime_checkable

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

    length: float  #: mm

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
class Cell:
    """The named devices of a work cell and the plan's nominal locations.

    ``locations`` seeds the plan's symbol table (``b1.get`` … ``b7.get``,
    ``centre``, ``table``); ``constants`` holds the cell's nominal numbers
    (``cube``, ``gap``, ``drop`` …).  These are the *nominal* values a planner
    or a programmer would know, never where things really are.
    """

    clock: Clock
    hand: Arm
    gripper: Gripper
    edge: Edge | None = None
    head: CameraHead | None = None
    camera: Camera | None = None
    left: Camera | None = None
    right: Camera | None = None
    locations: Mapping[str, Transform] = field(default_factory=dict)
    constants: Mapping[str, float] = field(default_factory=dict)
