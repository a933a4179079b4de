"""The optical sections of a cell file: ``[camera]``, ``[lamp]``, ``[overview]``, ``[stereo]`` (DESIGN §6).

Every field is optional and defaults to the SOMASS cell of thesis §4.3–§4.7
and the stereo head of §6.2; a field that is present but wrong is refused
with an error naming it (``[camera].focal: …``).  Ranges are ``[low, high]``
pairs: a run draws its camera placement, lens and robot errors inside them
from its seed (``sim.rig``), and never tells somass what it drew.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from sim.render import Lamp, Sensor
from sim.rtx import RTXRanges
from sim.stereo import StereoGeometry


class OpticsError(ValueError):
    """A bad optical field in a cell file; ``field`` names it (``[camera].focal``)."""

    def __init__(self, field_name: str, message: str):
        super().__init__(f"{field_name}: {message}")
        self.field = field_name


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


@dataclass(frozen=True)
class Optics:
    camera: CameraRanges = field(default_factory=CameraRanges)
    lamp: Lamp = field(default_factory=Lamp)
    overview: Overview = field(default_factory=Overview)
    stereo: StereoSpec = field(default_factory=StereoSpec)


# --- field readers ------------------------------------------------------------
def _table(m: Mapping[str, Any], key: str, where: str) -> Mapping[str, Any]:
    v = m.get(key, {})
    if not isinstance(v, Mapping):
        raise OpticsError(where, f"expected a table, got {v!r}")
    return v


def _unknown(t: Mapping[str, Any], allowed: set[str], where: str) -> None:
    for k in t:
        if k not in allowed:
            raise OpticsError(f"{where}.{k}", f"unknown field (known: {', '.join(sorted(allowed))})")


def _num(t, key, default, where, lo=-math.inf, hi=math.inf):
    if key not in t:
        return default
    v = t[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise OpticsError(f"{where}.{key}", f"expected a number, got {v!r}")
    if not lo <= v <= hi:
        raise OpticsError(f"{where}.{key}", f"{v} is outside [{lo}, {hi}]")
    return float(v)


def _vec(t, key, default, where, n, lo=-math.inf, hi=math.inf, integer=False):
    if key not in t:
        return default
    v = t[key]
    if not isinstance(v, list) or len(v) != n or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v):
        raise OpticsError(f"{where}.{key}", f"expected a list of {n} numbers, got {v!r}")
    if integer and not all(float(x).is_integer() for x in v):
        raise OpticsError(f"{where}.{key}", f"expected whole numbers, got {v!r}")
    if not all(lo <= x <= hi for x in v):
        raise OpticsError(f"{where}.{key}", f"{v} has a value outside [{lo}, {hi}]")
    return tuple(int(x) for x in v) if integer else tuple(float(x) for x in v)


def _range(t, key, default, where, lo=-math.inf, hi=math.inf):
    v = _vec(t, key, default, where, 2, lo, hi)
    if v[0] > v[1]:
        raise OpticsError(f"{where}.{key}", f"a range is [low, high], got {list(v)}")
    return v


def parse(cell: Mapping[str, Any]) -> Optics:
    """The optics of a cell from its parsed TOML (the mapping ``tomllib`` gives)."""
    d = Optics()
    c = _table(cell, "camera", "[camera]")
    _unknown(c, {"distance", "pitch", "yaw", "focal", "size", "period", "heading", "target", "rtx", "sensor"}, "[camera]")
    r = _table(c, "rtx", "[camera.rtx]")
    dr = RTXRanges()
    _unknown(r, set(RTXRanges.__dataclass_fields__), "[camera.rtx]")
    rtx = RTXRanges(
        accuracy=_range(r, "accuracy", dr.accuracy, "[camera.rtx]", 0.0, 50.0),
        large=_num(r, "large", dr.large, "[camera.rtx]", 0.0, 100.0),
        repeatability=_num(r, "repeatability", dr.repeatability, "[camera.rtx]", 0.0, 20.0),
        backlash=_range(r, "backlash", dr.backlash, "[camera.rtx]", 0.0, 10.0),
        scale=_num(r, "scale", dr.scale, "[camera.rtx]", 0.0, 0.5),
        mass=_range(r, "mass", dr.mass, "[camera.rtx]", 0.0, 5000.0),
        compliance=_vec(r, "compliance", dr.compliance, "[camera.rtx]", 2, 0.0, 100.0),
        speed=_num(r, "speed", dr.speed, "[camera.rtx]", 1e-3, 1e5),
        rate=_num(r, "rate", dr.rate, "[camera.rtx]", 1e-3, 1e4),
    )
    if rtx.large < rtx.accuracy[1]:
        raise OpticsError("[camera.rtx].large", f"the worst error ({rtx.large}) is smaller than the accuracy range {list(rtx.accuracy)}")
    s = _table(c, "sensor", "[camera.sensor]")
    ds = Sensor()
    _unknown(s, set(Sensor.__dataclass_fields__), "[camera.sensor]")
    sensor = Sensor(
        noise=_num(s, "noise", ds.noise, "[camera.sensor]", 0.0, 50.0),
        vignetting=_num(s, "vignetting", ds.vignetting, "[camera.sensor]", 0.0, 0.9),
        agc_target=_num(s, "agc_target", ds.agc_target, "[camera.sensor]", 1.0, 250.0),
        gain=_range(s, "gain", ds.gain, "[camera.sensor]", 0.01, 100.0),
        agc_tau=_num(s, "agc_tau", ds.agc_tau, "[camera.sensor]", 1e-4, 1e3),
        grain=_num(s, "grain", ds.grain, "[camera.sensor]", 0.0, 100.0),
        weave=_num(s, "weave", ds.weave, "[camera.sensor]", 0.0, 50.0),
        tone=_num(s, "tone", ds.tone, "[camera.sensor]", 0.0, 0.5),
    )
    dc = d.camera
    target = c.get("target")
    camera = CameraRanges(
        distance=_range(c, "distance", dc.distance, "[camera]", 50.0, 1e5),
        pitch=_range(c, "pitch", dc.pitch, "[camera]", -80.0, 85.0),
        yaw=_range(c, "yaw", dc.yaw, "[camera]", -180.0, 180.0),
        focal=_range(c, "focal", dc.focal, "[camera]", 10.0, 1e5),
        size=_vec(c, "size", dc.size, "[camera]", 2, 8, 8192, integer=True),
        period=_num(c, "period", dc.period, "[camera]", 1e-4, 10.0),
        heading=_num(c, "heading", dc.heading, "[camera]", -360.0, 360.0),
        target=None if target is None else _vec(c, "target", None, "[camera]", 3),
        rtx=rtx, sensor=sensor,
    )
    lt = _table(cell, "lamp", "[lamp]")
    _unknown(lt, {"position", "ambient", "diffuse"}, "[lamp]")
    dl = d.lamp
    lamp = Lamp(position=_vec(lt, "position", dl.position, "[lamp]", 3),
                ambient=_num(lt, "ambient", dl.ambient, "[lamp]", 0.0, 1.0),
                diffuse=_num(lt, "diffuse", dl.diffuse, "[lamp]", 0.0, 1.0))
    if lamp.position[2] <= 0:
        raise OpticsError("[lamp].position", "the lamp must be above the table (z > 0)")
    ot = _table(cell, "overview", "[overview]")
    _unknown(ot, {"eye", "target", "focal", "size"}, "[overview]")
    do = d.overview
    overview = Overview(eye=_vec(ot, "eye", do.eye, "[overview]", 3), target=_vec(ot, "target", do.target, "[overview]", 3),
                        focal=_num(ot, "focal", do.focal, "[overview]", 10.0, 1e5),
                        size=_vec(ot, "size", do.size, "[overview]", 2, 8, 8192, integer=True))
    if overview.eye == overview.target:
        raise OpticsError("[overview].eye", "the observer's eye is at its target")
    st = _table(cell, "stereo", "[stereo]")
    _unknown(st, {"baseline", "verge", "accuracy", "speed", "rate", "focal", "size", "period", "target", "heading", "pitch"}, "[stereo]")
    dsg, dst = StereoGeometry(), d.stereo
    stereo = StereoSpec(
        geometry=StereoGeometry(baseline=_num(st, "baseline", dsg.baseline, "[stereo]", 1.0, 5000.0),
                                verge=_num(st, "verge", dsg.verge, "[stereo]", 10.0, 1e5),
                                accuracy=_num(st, "accuracy", dsg.accuracy, "[stereo]", 0.0, 50.0),
                                speed=_num(st, "speed", dsg.speed, "[stereo]", 1e-3, 1e5),
                                rate=_num(st, "rate", dsg.rate, "[stereo]", 1e-3, 1e4)),
        focal=_num(st, "focal", dst.focal, "[stereo]", 10.0, 1e5),
        size=_vec(st, "size", dst.size, "[stereo]", 2, 8, 8192, integer=True),
        period=_num(st, "period", dst.period, "[stereo]", 1e-4, 10.0),
        target=_vec(st, "target", dst.target, "[stereo]", 3),
        heading=_num(st, "heading", dst.heading, "[stereo]", -360.0, 360.0),
        pitch=_num(st, "pitch", dst.pitch, "[stereo]", -80.0, 85.0),
    )
    return Optics(camera, lamp, overview, stereo)
