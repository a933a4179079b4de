"""The cameras of a cell and the robots carrying them, attached to its world (thesis §4.3, §4.5, §5.1, §6.2; docs/architecture.md §6).

:func:`attach` builds whatever the cell's ``[devices]`` declare
(:class:`somass.cellfile.DeviceDecl`), with the truth drawn from the seed:

* a head ``rtx``: the RTX arm holding one camera (:class:`sim.rtx.RTXHead`),
  placed per seed inside ``[camera]``'s ranges, aimed at the hand's start (or
  at ``[camera].target``) — the state the cell is in after ``sinit``;
* a head ``stereo`` (the precise arm of the default cell) or ``adept``
  (chapter 6's rig, the RTX manipulating): the stereo head of ``[stereo]``
  (:class:`sim.stereo.StereoHead`) with its left and right cameras, in the
  order the cell lists them;
* fixed cameras (chapter 5's pair): each stands within ``[fixed.NAME]``'s
  spread of its eye, aimed at its target;
* ``overview``: a fixed observer that never advances time and is never given
  to modules (``somass render --overview``).

The draws are made from ``sim.seeds.stream(seed, "camera")`` (the RTX
camera's placement and lens), ``"rtx"`` (its errors), ``"rtx-motion"``
(per-motion errors), ``"stereo"``, ``"fixed/<name>"`` and ``"noise/<camera>"``
(``noise/camera`` for the RTX's, ``noise/left`` and ``noise/right`` for a
stereo head's, ``noise/fixed/<name>`` for a fixed one); none of it is ever
told to somass.  The focal range is in pixels at 512 px width and scales with
the width.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from sim.camera import PinholeCamera, look_at, sight
from sim.grabber import FrameGrabber
from sim.head import Aim
from sim.optics import Optics, parse
from sim.render import Renderer
from sim.rtx import RTXErrors, RTXHead
from sim.seeds import stream
from sim.solid import Solid
from sim.stereo import StereoHead
from sim.stereo_head import adept_head
from somass.cellfile import DeviceDecl, devices_of, document_from_mapping
from somass.geometry import Transform

#: The heads that are a stereo head (two cameras, §6.2); ``rtx`` is the single camera's (§4.5).
STEREO_ROBOTS = ("stereo", "adept")
#: A fixed camera's stand as the observer draws it: a post (mm).
STAND = (40.0, 40.0, 60.0)


class FixedMount:
    """A fixed camera's stand: the lens it holds now (a bump, ``sim.faults``, replaces it; never for modules)."""

    def __init__(self, lens: PinholeCamera):
        self.lens = lens

    def __call__(self) -> PinholeCamera:
        return self.lens


@dataclass(frozen=True)
class Placement:
    """What a seed drew for a camera (truth: for tests and the notes, never for modules)."""

    target: tuple[float, float, float]
    distance: float
    pitch: float
    heading: float
    focal: float


@dataclass
class Rig:
    """The cell's heads and cameras by name, the observer, and what the seed drew."""

    heads: dict[str, Any]
    cameras: dict[str, FrameGrabber]
    carriers: dict[str, str]
    primary: str | None
    overview: FrameGrabber
    optics: Optics
    placement: Placement | None                   #: the RTX camera's, when the cell has one
    stands: dict[str, tuple[float, float, float]] = field(default_factory=dict)   #: fixed cameras' eyes
    mounts: dict[str, FixedMount] = field(default_factory=dict)   #: fixed cameras' stands (a bump moves them)

    # --- chapter 4's names (the rig of the default cell) -------------------
    @property
    def head(self) -> RTXHead | None:
        return self.heads.get("rtx")

    @property
    def camera(self) -> FrameGrabber | None:
        return self.cameras.get(self.primary) if self.primary is not None else None

    @property
    def stereo(self) -> StereoHead | None:
        for r in STEREO_ROBOTS:
            if r in self.heads:
                return self.heads[r]
        return None

    def _stereo_eye(self, i: int) -> FrameGrabber | None:
        names = [c for c, h in self.carriers.items() if h in STEREO_ROBOTS]
        return self.cameras[names[i]] if len(names) > i else None

    @property
    def left(self) -> FrameGrabber | None:
        return self._stereo_eye(0)

    @property
    def right(self) -> FrameGrabber | None:
        return self._stereo_eye(1)

    def bodies(self) -> list[Solid]:
        """The camera robots' heads and the fixed cameras' stands as solids (what the observer sees of them).

        A stereo head appears once it is used (moved, or one of its cameras
        grabbed): a chapter-4 cell shows the RTX only.
        """
        out = []
        if self.head is not None:
            out.append(Solid(self.head.truth.pose() @ Transform.trans(0, 0, -50), (50, 50, 110), "robot", "rtx"))
        st = self.stereo
        if st is not None:
            eyes = [g for g in (self.left, self.right) if g is not None]
            if st.motions or any(g.grabs for g in eyes):
                out.append(Solid(st.truth.pose() @ Transform.trans(0, 0, -30),
                                 (st.geometry.baseline + 50, 50, 60), "robot", "stereo"))
        for name, eye in self.stands.items():
            out.append(Solid(Transform.trans(*eye), STAND, "robot", f"fixed/{name}"))
        return out


def _hand_start(world) -> tuple[float, float, float]:
    pose = getattr(world, "hand_pose", None)
    if isinstance(pose, Transform):
        return pose.position
    return (0.0, 300.0, 300.0)


def place(optics: Optics, seed: int, hand_start) -> Placement:
    """Draw the RTX camera's placement and lens from the seed."""
    c = optics.camera
    rng = stream(seed, "camera")
    distance = float(rng.uniform(*c.distance))
    pitch = float(rng.uniform(*c.pitch))
    yaw = float(rng.uniform(*c.yaw))
    focal = float(rng.uniform(*c.focal)) * c.size[0] / 512.0
    target = tuple(float(v) for v in (c.target if c.target is not None else hand_start))
    return Placement(target, distance, pitch, c.heading + yaw, focal)


def _optics_and_devices(spec: Any) -> tuple[Optics, DeviceDecl]:
    optics = getattr(spec, "optics", None)
    devices = getattr(spec, "devices", None)
    if isinstance(optics, Optics) and isinstance(devices, DeviceDecl):
        return optics, devices
    if isinstance(spec, Mapping):
        doc = document_from_mapping(spec)
        return parse(doc), devices_of(doc)
    raise TypeError(f"attach needs a cell spec or the cell's parsed TOML (a mapping), not {type(spec).__name__}")


def attach(world, spec: Any, seed: int) -> Rig:
    """Build the cell's cameras and camera heads on *world* from its cell *spec* and *seed*.

    *spec* is a :class:`sim.cellfile.CellSpec` or the cell's parsed TOML.
    Raises :class:`sim.optics.OpticsError` naming the field for a bad optical field.
    """
    optics, decl = _optics_and_devices(spec)
    seed = int(seed)
    c = optics.camera
    sensor = c.sensor
    heads: dict[str, Any] = {}
    cameras: dict[str, FrameGrabber] = {}
    carriers: dict[str, str] = {}
    stands: dict[str, tuple[float, float, float]] = {}
    mounts: dict[str, FixedMount] = {}
    rig_box: list[Rig] = []
    pl = None

    def renderer(stream_name: str, size):
        return lambda: Renderer(size, optics.lamp, sensor, stream(seed, f"noise/{stream_name}"), seed)

    for h in decl.heads:
        if h.robot == "rtx":
            pl = place(optics, seed, _hand_start(world))
            head = RTXHead(world, Aim.towards(look_at_eye(pl), pl.target), RTXErrors.draw(stream(seed, "rtx"), c.rtx),
                           stream(seed, "rtx-motion"), c.rtx)
            world.add_actor(head)
            cameras[h.cameras[0]] = FrameGrabber(world, _rtx_lens(head, pl.focal, c.size), renderer("camera", c.size),
                                                 c.period)
        else:
            st = optics.stereo
            g = st.geometry
            if h.robot == "adept":      # chapter 6: the Adept's 5 DOF carry the head (sim.stereo_head)
                head = adept_head(world, st, seed)
            else:
                head = StereoHead(world, Aim.towards(_eye(st.target, g.verge, st.heading, st.pitch), st.target), g,
                                  stream(seed, "stereo"))
            world.add_actor(head)
            for cam, side in zip(h.cameras, ("left", "right")):
                cameras[cam] = FrameGrabber(world, _eye_lens(head, side, st.focal, st.size), renderer(side, st.size),
                                            st.period)
        heads[h.robot] = head
        for cam in h.cameras:
            carriers[cam] = h.robot
    for name in decl.fixed:
        fc = optics.fixed.get(name)
        if fc is None:
            raise ValueError(f"the fixed camera {name!r} has no [fixed.{name}] table")
        rng = stream(seed, f"fixed/{name}")
        eye = tuple(float(v) for v in np.asarray(fc.eye) + rng.uniform(-fc.spread, fc.spread, size=3))
        focal = float(rng.uniform(*fc.focal)) * fc.size[0] / 512.0
        mounts[name] = FixedMount(PinholeCamera(look_at(eye, fc.target), focal, fc.size))
        stands[name] = eye
        cameras[name] = FrameGrabber(world, mounts[name], renderer(f"fixed/{name}", fc.size), fc.period)

    ov = optics.overview
    ov_lens = PinholeCamera(look_at(ov.eye, ov.target), ov.focal, ov.size)
    overview = FrameGrabber(world, lambda: ov_lens, renderer("overview", ov.size), 0.0,
                            scene=lambda: list(world.solids()) + rig_box[0].bodies(), advances=False)
    rig = Rig(heads, cameras, carriers, decl.primary, overview, optics, pl, stands, mounts)
    rig_box.append(rig)
    return rig


def _rtx_lens(head: RTXHead, focal: float, size):
    """The RTX camera's lens where the head truly is (cached while the head stands still)."""
    cache: dict[str, Any] = {"pose": None, "lens": None}

    def lens() -> PinholeCamera:
        aim = head.truth
        if cache["pose"] is not aim:
            cache["pose"], cache["lens"] = aim, PinholeCamera(aim.pose(), focal, size)
        return cache["lens"]
    return lens


def _eye_lens(head: StereoHead, side: str, focal: float, size):
    """One stereo camera's lens where the head truly is (cached while the head stands still)."""
    cache: dict[str, Any] = {"aim": None, "lens": None}

    def lens() -> PinholeCamera:
        aim = head.truth
        if cache["aim"] is not aim:
            cache["aim"], cache["lens"] = aim, PinholeCamera(head.eye(side, aim), focal, size)
        return cache["lens"]
    return lens


def _eye(target, distance, heading, pitch):
    return tuple(np.asarray(target, dtype=float) - distance * sight(heading, pitch))


def look_at_eye(pl: Placement):
    """Where the camera of a placement is."""
    return _eye(pl.target, pl.distance, pl.heading, pl.pitch)
