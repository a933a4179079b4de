"""A camera device: optics on a head, a renderer, and the frame grabber's clock (thesis §4.3, §8.7; docs/architecture.md §5).

This is what a behavioural module holds as a :class:`somass.devices.Camera`.
Grabbing a frame is reading a sensor, so it advances the world's clock by the
frame period first (the world, the hand and the head move meanwhile) and then
renders what the camera sees at that moment.  A window of interest costs the
share of the period its area is of the frame (never less than
``MIN_SHARE`` of it: the digitiser's fixed overhead), which is why the thesis's
routines use windows in tight loops (§8.7: 8 Hz for 200×318, 12.5 Hz for
40×40).

An observer (``advances=False``) renders the world as it is and never moves
time: the overview picture a user looks at, never given to modules.
"""
from __future__ import annotations

from typing import Callable, Iterable

import numpy as np

from sim.camera import PinholeCamera
from sim.render import Renderer
from sim.solid import Solid

#: The least share of a frame period any grab costs.
MIN_SHARE = 1.0 / 16.0


class FrameGrabber:
    """:class:`somass.devices.Camera` on the simulated world."""

    def __init__(self, world, optics: Callable[[], PinholeCamera], make_renderer: Callable[[], Renderer],
                 period: float, scene: Callable[[], Iterable[Solid]] | None = None, advances: bool = True):
        self._world = world
        self._optics = optics
        self._make = make_renderer
        self._renderer: Renderer | None = None
        self._period = float(period)
        self._scene = scene or world.solids
        self._advances = advances
        self._size = tuple(optics().size)
        self.grabs = 0

    @property
    def size(self) -> tuple[int, int]:
        return self._size  # type: ignore[return-value]

    @property
    def period(self) -> float:
        return self._period if self._advances else 0.0

    @property
    def lens(self) -> PinholeCamera:
        """The true camera now (sim only: tests and pictures; never for modules)."""
        return self._optics()

    def cost(self, window: tuple[int, int, int, int] | None) -> float:
        """Seconds a grab of *window* (or a full frame) advances the clock."""
        if not self._advances:
            return 0.0
        if window is None:
            return self._period
        w, h = self._size
        share = max(1, int(window[2])) * max(1, int(window[3])) / float(w * h)
        return self._period * min(1.0, max(MIN_SHARE, share))

    def grab(self, window: tuple[int, int, int, int] | None = None, colour: bool = False) -> np.ndarray:
        """Let a frame period pass, then take the picture (or the window x, y, w, h of it)."""
        if window is not None and len(window) != 4:
            raise ValueError(f"a window is (x, y, w, h), not {window!r}")
        dt = self.cost(window)
        if dt > 0:
            self._world.advance(dt)
        if self._renderer is None:
            self._renderer = self._make()
        self.grabs += 1
        return self._renderer.render(self._optics(), self._scene(), colour=colour, window=window,
                                     dt=dt if self._advances else None)
