"""Chapter 6's stereo head as the Adept carries it: 5 DOF, motions that can be stopped (thesis §6.2, §6.4, §6.7).

"An Adept-One industrial robot, with 5 DOF, is used to carry a mobile stereo
head" (§6.2).  The Adept is a SCARA (x, y, z and a turn about the vertical)
with, here as in chapter 4's cell, a wrist pitch; holding the head, those are
the head's five degrees of freedom:

* **x, y, z**: the head's centre (midway between the optical centres);
* **pan**: a turn about the vertical (the SCARA's joint 4), the heading of the
  line of sight;
* **tilt**: the wrist pitch, how far the line of sight looks down.

There is no roll: the baseline stays horizontal.  ``move(dx, dy, dz)`` is a
plain translation along the head's own axes (x image-right, y image-down, z
along the line of sight), appendix A's ``head-move``: "move head relate to the
current position along x or y or z reference to head coordinate".  Keeping
the target in view while moving is not the device's business but
``head-centre``'s (§7.5), so the elliptical path of §6.4 comes from the
modules, as in the thesis.  (``sim.stereo.StereoHead``, the default cell's
stand-by head, instead swings its ``move`` round the point it verges on.)

Motions are asynchronous and can be interrupted (§6.7: the mating loop is
"start a motion, grab a window, process, until the condition, then stop"):
``stop()`` (``sim.head.Head``'s) halts the head where it is at that instant,
and the controller then believes it is where it stopped.  Motions that would put an optical centre
within ``FLOOR`` mm of the table are refused by name (a ``ValueError``, which
the module calling it reports).
"""
from __future__ import annotations

import numpy as np

from sim.active_start import StartDraw, draw
from sim.camera import sight
from sim.head import Aim
from sim.seeds import stream
from sim.stereo import StereoGeometry, StereoHead

#: mm: no optical centre may come lower than this above the table (the head's housing would touch it).
FLOOR = 15.0


class ActiveHead(StereoHead):
    """A :class:`somass.devices.CameraHead` (with ``stop``): two verged cameras on the Adept's 5 DOF."""

    def __init__(self, world, start: Aim, geometry: StereoGeometry, rng: np.random.Generator):
        super().__init__(world, start, geometry, rng)
        self.start_draw: StartDraw | None = None   #: what the seed drew for the start (sim only)

    # --- CameraHead ---------------------------------------------------------
    def move(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> None:
        """Start a translation along the head's own axes (mm): x image-right, y image-down, z along the sight."""
        self._command(self.belief.along(float(dx), float(dy), float(dz)))

    def zoom(self, d: float) -> None:
        """Start a motion of *d* mm along the line of sight (in, towards what it looks at, is positive)."""
        self.move(0.0, 0.0, d)

    # --- the motion -----------------------------------------------------------
    def _command(self, aim: Aim) -> None:
        for side in ("left", "right"):
            z = float(self.eye(side, aim).matrix[2, 3])
            if z < FLOOR:
                raise ValueError(f"stereo head: that motion would take the {side} camera to {z:.0f} mm above "
                                 f"the table (at least {FLOOR:g} mm)")
        super()._command(aim)


def adept_head(world, spec, seed: int) -> ActiveHead:
    """The Adept's stereo head for a cell's ``[stereo]`` *spec* (:class:`sim.optics.StereoSpec`) and *seed*.

    With ``[stereo.start] drawn = true`` the start is drawn from the seed
    (``sim.seeds.stream(seed, "stereo/start")``, :mod:`sim.active_start`) for
    the first two parts on the table; otherwise the head starts the verge
    distance from ``[stereo].target``, looking along ``heading`` and ``pitch``.
    What was drawn is kept as ``head.start_draw`` (truth, never for modules).
    """
    g = spec.geometry
    draw_ = None
    if spec.start.drawn:
        parts = [world.parts[n] for n in sorted(world.parts)]
        draw_ = draw(stream(seed, "stereo/start"), spec.start, [(p.x, p.y, p.z) for p in parts], g.baseline)
        start = draw_.aim
    else:
        eye = np.asarray(spec.target, dtype=float) - g.verge * sight(spec.heading, spec.pitch)
        start = Aim.towards(eye, spec.target)
    head = ActiveHead(world, start, g, stream(seed, "stereo"))
    head.start_draw = draw_
    return head
