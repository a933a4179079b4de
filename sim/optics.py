"""The optical sections of a cell file: ``[camera]``, ``[lamp]``, ``[overview]``, ``[stereo]``, ``[fixed.NAME]`` (docs/architecture.md §6).

Every field is optional and defaults to the SOMASS cell of thesis §4.3–§4.7
and the stereo head of §6.2.  Ranges are ``[low, high]`` pairs: a run draws
its camera placement, lens and robot errors inside them from its seed
(``sim.rig``), and never tells somass what it drew.

The sections are declared, not parsed by hand: each is a frozen dataclass
whose defaults give the types, and :data:`BOUNDS` the ranges; the one
:class:`somass.cellfile.schema.Reader` fills them and names a bad field at
its line (``x.toml:93:1: error: field camera.focal: …``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from sim.active_start import StereoStart
from sim.render import Lamp, Sensor
from sim.rtx import RTXRanges
from sim.stereo import StereoGeometry
from somass.cellfile import CellDocument, CellFileError, document_from_mapping
from somass.cellfile.schema import Bound, Reader


class OpticsError(CellFileError):
    """A bad optical field of a cell file (a :class:`~somass.cellfile.CellFileError`; ``field`` names it)."""


@dataclass(frozen=True)
class CameraRanges:
    """Where the RTX's camera may be, per seed (§4.3, §4.7; a 16 mm lens ≈ 900 px at 512×512)."""

    distance: tuple[float, float] = (500.0, 1500.0)   # mm from the target along the line of sight
    pitch: tuple[float, float] = (25.0, 50.0)         # degrees below the horizontal
    yaw: tuple[float, float] = (-15.0, 15.0)          # degrees off head-on
    focal: tuple[float, float] = (850.0, 950.0)       # px at 512 px image width
    size: tuple[int, int] = (512, 512)
    period: float = 0.04                              # s per full frame
    heading: float = 0.0                              # head-on line of sight (degrees from +x): across the jaws
    target: tuple[float, float, float] | None = None  # None: the hand's start
    rtx: RTXRanges = field(default_factory=RTXRanges)
    sensor: Sensor = field(default_factory=Sensor)


@dataclass(frozen=True)
class Overview:
    """The fixed observer camera (never given to modules, never advances time)."""

    eye: tuple[float, float, float] = (-250.0, -650.0, 1250.0)
    target: tuple[float, float, float] = (-20.0, 430.0, 0.0)
    focal: float = 900.0
    size: tuple[int, int] = (800, 600)


@dataclass(frozen=True)
class StereoSpec:
    """The stereo head of §6.2 and where it starts."""

    geometry: StereoGeometry = field(default_factory=StereoGeometry)
    focal: float = 560.0                             # px: a 7.5 mm lens on a small CCD
    size: tuple[int, int] = (512, 512)
    period: float = 0.04
    target: tuple[float, float, float] = (0.0, 300.0, 0.0)   # the fixation point it starts on
    heading: float = 0.0
    pitch: float = 30.0
    start: StereoStart = field(default_factory=StereoStart)   # [stereo.start]: a start drawn per seed (chapter 6)


@dataclass(frozen=True)
class FixedCamera:
    """A camera on a stand (chapter 5's pair, §5.1): where it stands, drawn per seed, and its lens.

    The eye is drawn within ± ``spread`` mm of ``eye`` on each axis and aimed
    at ``target``; the focal length (px at 512 px width) within ``focal``.
    """

    eye: tuple[float, float, float] = (0.0, -400.0, 700.0)
    spread: float = 20.0
    target: tuple[float, float, float] = (0.0, 300.0, 0.0)
    focal: tuple[float, float] = (850.0, 950.0)
    size: tuple[int, int] = (512, 512)
    period: float = 0.04


@dataclass(frozen=True)
class Optics:
    camera: CameraRanges = field(default_factory=CameraRanges)
    lamp: Lamp = field(default_factory=Lamp)
    overview: Overview = field(default_factory=Overview)
    stereo: StereoSpec = field(default_factory=StereoSpec)
    fixed: Mapping[str, FixedCamera] = field(default_factory=dict)


_SIZE = Bound(8, 8192, integer=True)
_PERIOD = Bound(1e-4, 10.0)
_FOCAL = Bound(10.0, 1e5)
_PITCH = Bound(-80.0, 85.0)
_HEADING = Bound(-360.0, 360.0)
_SPEED = Bound(1e-3, 1e5)
_RATE = Bound(1e-3, 1e4)
_PLACE = Bound(-1e5, 1e5)

#: The ranges of every optical field (the types come from the dataclasses' defaults).
BOUNDS: Mapping[str, Mapping[str, Any]] = {
    "camera": {
        "distance": Bound(50.0, 1e5, pair=True), "pitch": Bound(-80.0, 85.0, pair=True),
        "yaw": Bound(-180.0, 180.0, pair=True), "focal": Bound(10.0, 1e5, pair=True), "size": _SIZE,
        "period": _PERIOD, "heading": _HEADING, "target": Bound(-1e5, 1e5, n=3),
        "rtx": {"accuracy": Bound(0.0, 50.0, pair=True), "large": Bound(0.0, 100.0),
                "repeatability": Bound(0.0, 20.0), "backlash": Bound(0.0, 10.0, pair=True),
                "scale": Bound(0.0, 0.5), "mass": Bound(0.0, 5000.0, pair=True),
                "compliance": Bound(0.0, 100.0), "speed": _SPEED, "rate": _RATE},
        "sensor": {"noise": Bound(0.0, 50.0), "vignetting": Bound(0.0, 0.9), "agc_target": Bound(1.0, 250.0),
                   "gain": Bound(0.01, 100.0, pair=True), "agc_tau": Bound(1e-4, 1e3), "grain": Bound(0.0, 100.0),
                   "weave": Bound(0.0, 50.0), "tone": Bound(0.0, 0.5)},
    },
    "lamp": {"position": _PLACE, "ambient": Bound(0.0, 1.0), "diffuse": Bound(0.0, 1.0)},
    "overview": {"eye": _PLACE, "target": _PLACE, "focal": _FOCAL, "size": _SIZE},
    "stereo": {"baseline": Bound(1.0, 5000.0), "verge": Bound(10.0, 1e5), "accuracy": Bound(0.0, 50.0),
               "speed": _SPEED, "rate": _RATE, "focal": _FOCAL, "size": _SIZE, "period": _PERIOD,
               "target": _PLACE, "heading": _HEADING, "pitch": _PITCH,
               "start": {"distance": Bound(50.0, 1e4, pair=True), "pitch": Bound(-80.0, 85.0, pair=True),
                         "heading": Bound(-360.0, 360.0, pair=True), "occluded": Bound(0.0, 1.0),
                         "jitter": Bound(0.0, 90.0), "aim": Bound(0.0, 1000.0)}},
    "fixed": {"eye": _PLACE, "spread": Bound(0.0, 1000.0), "target": _PLACE, "focal": Bound(10.0, 1e5, pair=True),
              "size": _SIZE, "period": _PERIOD},
}

#: ``[stereo]`` is written flat: these of its keys belong to the head's geometry.
_STEREO_GEOMETRY = ("baseline", "verge", "accuracy", "speed", "rate")


def parse(cell: Mapping[str, Any] | CellDocument, reader: Reader | None = None) -> Optics:
    """The optics of a cell, from its document (or the mapping ``tomllib`` gives).

    Raises :class:`OpticsError` naming the field (and, from a document, its line).
    """
    doc = cell if isinstance(cell, CellDocument) else document_from_mapping(cell)
    r = reader or doc.reader()
    try:
        return _parse(doc.data, r)
    except OpticsError:
        raise
    except CellFileError as exc:
        raise OpticsError(exc.path, exc.message, exc.field, exc.line, exc.col) from None


def _parse(d: Mapping[str, Any], r: Reader) -> Optics:
    camera = r.fill(CameraRanges(), r.table(d, "camera"), "camera", BOUNDS["camera"])
    if camera.rtx.large < camera.rtx.accuracy[1]:
        raise r.fail("camera.rtx.large", f"the worst error ({camera.rtx.large:g}) is smaller than "
                                         f"the accuracy range {list(camera.rtx.accuracy)}")
    lamp = r.fill(Lamp(), r.table(d, "lamp"), "lamp", BOUNDS["lamp"])
    if lamp.position[2] <= 0:
        raise r.fail("lamp.position", "the lamp must be above the table (z > 0)")
    overview = r.fill(Overview(), r.table(d, "overview"), "overview", BOUNDS["overview"])
    if overview.eye == overview.target:
        raise r.fail("overview.eye", "the observer's eye is at its target")
    st = r.table(d, "stereo")
    geometry = r.fill(StereoGeometry(), {k: v for k, v in st.items() if k in _STEREO_GEOMETRY}, "stereo",
                      BOUNDS["stereo"])
    stereo = r.fill(StereoSpec(geometry=geometry), {k: v for k, v in st.items() if k not in _STEREO_GEOMETRY},
                    "stereo", BOUNDS["stereo"], shared=_STEREO_GEOMETRY)
    fixed = {}
    for name, tab in r.table(d, "fixed").items():
        if not isinstance(tab, Mapping):
            raise r.fail(f"fixed.{name}", "expected a table")
        cam = r.fill(FixedCamera(), tab, f"fixed.{name}", BOUNDS["fixed"])
        if math.dist(cam.eye, cam.target) <= cam.spread * math.sqrt(3):
            raise r.fail(f"fixed.{name}.eye", "the camera may stand at its target (eye within spread of target)")
        fixed[name] = cam
    return Optics(camera, lamp, overview, stereo, fixed)
