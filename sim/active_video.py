"""``somass run --video`` on chapter 6's cell: the head's two views beside the overview, as the head moves.

Chapter 6 is about where the cameras go (§6.3: "the movement of the camera
pair is determined by continuously tracking ... the selected features",
§6.1), so a video of the overview alone hides what the modules see.  On a
cell with the moving stereo head (the Adept's, ``adept``) each video frame
is the overview with the left and right cameras' views stacked beside it.

The views are *observers*, as ``sim/keyframes.py``'s are: grabbers on the
same true lenses that never advance the clock (``advances=False``), each with
a renderer of its own drawing its noise from its own stream
(``noise/video/<name>``), so a run with ``--video`` is the same run as one
without it.
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np

from sim.grabber import FrameGrabber
from sim.render import Renderer
from sim.seeds import stream

#: the cameras shown, top to bottom, and the head that carries them
CAMERAS, HEAD = ("left", "right"), "adept"


def head_views(simcell: Any) -> Callable[[np.ndarray], np.ndarray] | None:
    """For a cell with the moving stereo head: ``compose(overview_bgr)`` -> the overview with the head's two
    views beside it (each scaled to half the overview's height, named in its corner); else None."""
    import cv2

    rig = simcell.rig
    if rig is None or HEAD not in rig.heads or not all(n in rig.cameras for n in CAMERAS):
        return None
    seed, world = int(simcell.seed), simcell.world
    lamp, sensor = rig.optics.lamp, rig.optics.camera.sensor
    views = {}
    for name in CAMERAS:
        g = rig.cameras[name]
        views[name] = FrameGrabber(world, lambda g=g: g.lens,
                                   lambda name=name, g=g: Renderer(g.size, lamp, sensor,
                                                                   stream(seed, f"noise/video/{name}"), seed),
                                   0.0, advances=False)

    def compose(overview: np.ndarray) -> np.ndarray:
        h = overview.shape[0]
        side = h // len(CAMERAS)
        tiles = []
        for name, view in views.items():
            img = view.grab(colour=True)
            if img.ndim == 2:
                img = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
            tile = cv2.resize(img, (side, side), interpolation=cv2.INTER_AREA)
            cv2.putText(tile, name, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
            tiles.append(tile)
        column = np.vstack(tiles)
        if column.shape[0] < h:
            column = np.vstack([column, np.zeros((h - column.shape[0], side, 3), np.uint8)])
        return np.hstack([overview, column])
    return compose
