"""The cameras of a cell, attached to its world (thesis §4.3, §4.5, §6.2; DESIGN §6).

:func:`attach` builds, from a cell's optical sections and a seed:

* ``head``: the RTX arm holding the single camera (:class:`sim.rtx.RTXHead`),
  placed per seed inside ``[camera]``'s ranges, aimed at the hand's start
  (or at ``[camera].target``) — the state the cell is in after ``sinit``;
* ``camera``: that camera (:class:`sim.grabber.FrameGrabber`);
* ``stereo``, ``left``, ``right``: the stereo head of chapter 6 and its two
  cameras;
* ``overview``: a fixed observer that never advances time and is never given
  to modules (``somass render --overview``).

The draws are made from ``sim.seeds.stream(seed, "camera")`` (placement and
lens), ``"rtx"`` (its errors), ``"rtx-motion"`` (per-motion errors),
``"stereo"`` and ``"noise/<camera>"``; none of it is ever told to somass.
The focal range is in pixels at 512 px width and scales with the width.
"""
from __future__ import annotations

from dataclasses import dataclass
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
from somass.geometry import Transform


@dataclass(frozen=True)
class Placement:
    """What a seed drew for the RTX's camera (truth: for tests and the notes, never for modules)."""

    target: tuple[float, float, float]
    distance: float
    pitch: float
    heading: float
    focal: float


@dataclass
class Rig:
    head: RTXHead
    camera: FrameGrabber
    stereo: StereoHead
    left: FrameGrabber
    right: FrameGrabber
    overview: FrameGrabber
    optics: Optics
    placement: Placement

    def bodies(self) -> list[Solid]:
        """The camera robots' heads as solids (what the observer sees of them).

        The stereo head appears once it is used (moved, or one of its cameras
        grabbed): a chapter-4 cell has the RTX only.
        """
        out = [Solid(self.head.truth.pose() @ Transform.trans(0, 0, -50), (50, 50, 110), "robot", "rtx")]
        if self.stereo.motions or self.left.grabs or self.right.grabs:
            out.append(Solid(self.stereo.truth.pose() @ Transform.trans(0, 0, -30),
                             (self.stereo.geometry.baseline + 50, 50, 60), "robot", "stereo"))
        return out


def _cell_mapping(spec: Any) -> Mapping[str, Any]:
    if isinstance(spec, Mapping):
        return spec
    for name in ("raw", "data", "toml"):
        m = getattr(spec, name, None)
        if isinstance(m, Mapping):
            return m
    raise TypeError(f"attach needs the cell's parsed TOML (a mapping), not {type(spec).__name__}")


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


def attach(world, spec: Any, seed: int) -> Rig:
    """Build the cell's cameras on *world* from its cell *spec* (parsed TOML) and *seed*.

    Raises :class:`sim.optics.OpticsError` naming the field for a bad optical field.
    """
    optics = parse(_cell_mapping(spec))
    seed = int(seed)
    c = optics.camera
    pl = place(optics, seed, _hand_start(world))
    start = Aim.towards(look_at_eye(pl), pl.target)
    head = RTXHead(world, start, RTXErrors.draw(stream(seed, "rtx"), c.rtx), stream(seed, "rtx-motion"), c.rtx)
    world.add_actor(head)

    st = optics.stereo
    g = st.geometry
    s_aim = Aim.towards(_eye(st.target, g.verge, st.heading, st.pitch), st.target)
    stereo = StereoHead(world, s_aim, g, stream(seed, "stereo"))
    world.add_actor(stereo)

    def renderer(name: str, size):
        return lambda: Renderer(size, optics.lamp, c.sensor, stream(seed, f"noise/{name}"), seed)

    rig_box: list[Rig] = []
    cam_lens = {"pose": None, "lens": None}

    def rtx_lens() -> PinholeCamera:
        aim = head.truth
        if cam_lens["pose"] is not aim:
            cam_lens["pose"], cam_lens["lens"] = aim, PinholeCamera(aim.pose(), pl.focal, c.size)
        return cam_lens["lens"]

    def eye_lens(side: str):
        cache = {"aim": None, "lens": None}

        def lens() -> PinholeCamera:
            aim = stereo.truth
            if cache["aim"] is not aim:
                cache["aim"], cache["lens"] = aim, PinholeCamera(stereo.eye(side, aim), st.focal, st.size)
            return cache["lens"]
        return lens

    ov = optics.overview
    ov_lens = PinholeCamera(look_at(ov.eye, ov.target), ov.focal, ov.size)
    camera = FrameGrabber(world, rtx_lens, renderer("camera", c.size), c.period)
    left = FrameGrabber(world, eye_lens("left"), renderer("left", st.size), st.period)
    right = FrameGrabber(world, eye_lens("right"), renderer("right", st.size), st.period)
    overview = FrameGrabber(world, lambda: ov_lens, renderer("overview", ov.size), 0.0,
                            scene=lambda: list(world.solids()) + rig_box[0].bodies(), advances=False)
    rig = Rig(head, camera, stereo, left, right, overview, optics, pl)
    rig_box.append(rig)
    return rig


def _eye(target, distance, heading, pitch):
    return tuple(np.asarray(target, dtype=float) - distance * sight(heading, pitch))


def look_at_eye(pl: Placement):
    """Where the camera of a placement is."""
    return _eye(pl.target, pl.distance, pl.heading, pl.pitch)
