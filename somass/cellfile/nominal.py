"""The nominal cell: what a plan, a planner or a programmer may know of a work cell (thesis §3.3, §4.1.3).

Frozen values, read once from the cell file by :mod:`somass.cellfile.load`:
the constants (``cube``, ``gap``, ``drop``), the named locations, how each
part lies before it is picked up, the regrasp table, the hand's and the
edge's size, and which devices the cell has.  Nothing here is truth: where
things really are, and how wrong the robots and cameras are, is drawn by the
simulator from the sections only it reads (``docs/cell.md``).
"""
from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

from somass.devices import HandShape
from somass.geometry import Transform

Coords = tuple[float, float, float, float]   #: a location as a cell file writes it: x, y, z (mm), yaw (degrees)


@dataclass(frozen=True)
class PartDesc:
    """One part as the cell file lists it: its piece, nominal get location and presentation."""

    name: str
    piece: str
    get: Coords
    cubes: tuple[tuple[int, int, int], ...]   #: cube cells in get's frame, cube units, bottom layer at k = 0


@dataclass(frozen=True)
class EdgeShape:
    """SOMASS's sweeping edge (figure 4-6), nominally: whether one is fitted, its length and thickness (mm)."""

    fitted: bool = True
    length: float = 160.0      #: along the hand's y axis
    thickness: float = 10.0    #: along the hand's x axis: the pushing direction


@dataclass(frozen=True)
class RegraspDesc:
    """The small regrasp table (§4.1.3): the centre of its top and the top's size (mm)."""

    x: float = 260.0
    y: float = 120.0
    height: float = 60.0
    size: tuple[float, float] = (50.0, 50.0)


@dataclass(frozen=True)
class HeadDecl:
    """A robot that carries cameras, and their names in order (a stereo head's left camera first)."""

    robot: str
    cameras: tuple[str, ...]


@dataclass(frozen=True)
class DeviceDecl:
    """Which devices a cell has (``[devices]``; thesis §4.3, §5.1, §6.2).

    ``manipulator`` is the robot holding the hand, gripper and edge;
    ``heads`` the robots carrying cameras; ``fixed`` the cameras that stand
    still; ``primary`` the camera a single-camera module uses when it names
    none.  The default is chapter 4's rig: the Adept manipulates, the RTX
    carries the camera ``eye``, and the stereo head of chapter 6 stands by.
    """

    manipulator: str = "adept"
    heads: tuple[HeadDecl, ...] = (HeadDecl("rtx", ("eye",)), HeadDecl("stereo", ("left", "right")))
    fixed: tuple[str, ...] = ()
    primary: str | None = "eye"

    @property
    def cameras(self) -> tuple[str, ...]:
        """Every camera's name: the carried ones head by head, then the fixed ones."""
        return tuple(c for h in self.heads for c in h.cameras) + self.fixed

    def carrier(self, camera: str) -> str | None:
        """The robot carrying *camera*, or None for a fixed camera (or none of that name)."""
        for h in self.heads:
            if camera in h.cameras:
                return h.robot
        return None

    def head(self, robot: str) -> HeadDecl | None:
        for h in self.heads:
            if h.robot == robot:
                return h
        return None


@dataclass(frozen=True)
class NominalCell:
    """A validated cell file, as the software sees it."""

    path: str
    name: str
    cube: float
    gap: float
    drop: float
    places: Mapping[str, Coords]          #: every named location as written, ``bN.get`` included
    parts: Mapping[str, PartDesc]
    regrasp: RegraspDesc | None
    hand: HandShape
    edge: EdgeShape
    devices: DeviceDecl

    def __post_init__(self) -> None:
        object.__setattr__(self, "places", MappingProxyType(dict(self.places)))
        object.__setattr__(self, "parts", MappingProxyType(dict(self.parts)))

    @property
    def constants(self) -> dict[str, float]:
        """The cell's nominal numbers a plan may use by name."""
        return {"cube": self.cube, "gap": self.gap, "drop": self.drop}

    @property
    def locations(self) -> dict[str, Transform]:
        """The named locations as transformations (``TRANS(x, y, z):RZ(yaw)``)."""
        return {k: Transform.xyz_rz(*v) for k, v in self.places.items()}
