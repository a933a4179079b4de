"""Keyframes for a run's report: what the cameras saw at each plan line, taken without touching the run.

``somass run --report`` shows, at each plan line, the overview of the cell
and the view of every module camera that has been used so far (thesis §4.3:
the RTX's camera; §6.2: the stereo pair).  Taking them must not change the
run: a module camera's own grabber advances the clock, and its renderer's
automatic gain and noise are state the next frame depends on.  So each view
here is an *observer* (``advances=False``) on the same true lens, with a
renderer of its own drawing its noise from its own stream
(``noise/keyframe/<name>``): the run's numbers are those of a run without
a report.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from sim.grabber import FrameGrabber
from sim.render import Renderer
from sim.seeds import stream


def _cameras(rig: Any) -> dict[str, Any]:
    named = getattr(rig, "cameras", None)
    if isinstance(named, dict):
        return dict(named)
    return {n: g for n in ("camera", "left", "right") if (g := getattr(rig, n, None)) is not None}


class Keyframes:
    """Observers of a built cell: ``take()`` renders the overview and each module camera used so far."""

    def __init__(self, simcell: Any):
        self._world = simcell.world
        rig = simcell.rig
        self._rig = rig
        self._views: dict[str, FrameGrabber] = {}
        self._sources: dict[str, Any] = {}
        if rig is None:
            return
        seed = int(simcell.seed)
        optics = rig.optics
        lamp, sensor = optics.lamp, optics.camera.sensor

        def renderer(name: str, size):
            return lambda: Renderer(size, lamp, sensor, stream(seed, f"noise/keyframe/{name}"), seed)

        ov = rig.overview
        if ov is not None:
            self._views["overview"] = FrameGrabber(self._world, lambda: ov.lens, renderer("overview", ov.size), 0.0,
                                                   scene=ov._scene, advances=False)
        for name, g in _cameras(rig).items():
            self._sources[name] = g
            self._views[name] = FrameGrabber(self._world, lambda g=g: g.lens, renderer(name, g.size), 0.0,
                                             advances=False)

    def take(self) -> dict[str, np.ndarray]:
        """The overview, then every module camera that has grabbed a frame so far (colour, BGR)."""
        out = {}
        for name, view in self._views.items():
            src = self._sources.get(name)
            if src is not None and not src.grabs:
                continue
            out[name] = view.grab(colour=True)
        return out
