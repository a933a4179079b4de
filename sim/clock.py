"""The cell's clock: simulated time that passes only when a program waits (docs/architecture.md §5).

``sleep(dt)`` is the world advancing by *dt*: the physics and every actor run
meanwhile.  There are no wall-clock sleeps anywhere, so the same seed gives
the same run bit for bit.
"""
from __future__ import annotations

from sim.world import World


class SimClock:
    """:class:`somass.devices.Clock` over a :class:`sim.world.World`."""

    def __init__(self, world: World):
        self.world = world

    @property
    def now(self) -> float:
        return self.world.now

    def sleep(self, dt: float) -> None:
        if dt < 0:
            raise ValueError("sleep: negative time")
        self.world.advance(dt)
