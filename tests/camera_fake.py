"""A tiny stand-in for sim.world, with the contract the renderer and the heads rely on.

``solids()``, ``now``, ``advance(dt)`` and ``add_actor(a)`` (``a.step(dt)``
every physics step), and nothing else: the camera tests run without the
physics.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

from sim.solid import Solid
from somass.geometry import Transform

ROOT = Path(__file__).resolve().parents[1]
CELL = ROOT / "plans" / "cells" / "default.toml"


def cell_spec() -> dict:
    with open(CELL, "rb") as f:
        return tomllib.load(f)


def part_solids(spec: dict, cube: float = 30.0) -> list[Solid]:
    out = []
    for name, part in spec["parts"].items():
        x, y, z, yaw = part["get"]
        base = Transform.xyz_rz(x, y, z, yaw)
        for i, (a, b, c) in enumerate(part["cubes"]):
            pose = base @ Transform.trans(a * cube, b * cube, (c + 0.5) * cube)
            out.append(Solid(pose, (cube, cube, cube), "wood", name))
    return out


def hand_solids(x: float, y: float, z: float, yaw: float = 0.0, opening: float = 50.0) -> list[Solid]:
    """A black hand whose fingertips end at height z, white tips, a green marker on top.

    As in ``sim.world``, the jaws close along the hand's y axis.
    """
    h = Transform.xyz_rz(x, y, z, yaw)
    out = [Solid(h @ Transform.trans(0, 0, 95), (40, 70, 50), "hand", "hand"),
           Solid(h @ Transform.trans(0, 0, 122), (24, 24, 4), "marker", "hand")]
    for s in (-1, 1):
        out.append(Solid(h @ Transform.trans(0, s * (opening / 2 + 4), 45), (18, 8, 50), "finger", "finger"))
        out.append(Solid(h @ Transform.trans(0, s * (opening / 2 + 4), 6), (18, 8, 12), "fingertip", "finger"))
    return out


class FakeWorld:
    """Fixed step, actors stepped in order, a settable list of solids."""

    STEP = 0.005

    def __init__(self, solids=None):
        self.now = 0.0
        self.actors = []
        self.extra: list[Solid] = list(solids or [])
        self.advanced = []

    def solids(self) -> list[Solid]:
        return list(self.extra)

    def add_actor(self, a) -> None:
        self.actors.append(a)

    def advance(self, dt: float) -> None:
        self.advanced.append(dt)
        t_end = self.now + dt
        while self.now < t_end - 1e-12:
            h = min(self.STEP, t_end - self.now)
            for a in self.actors:
                a.step(h)
            self.now += h


def default_world(hand=(-80.0, 480.0, 60.0)) -> FakeWorld:
    spec = cell_spec()
    return FakeWorld(part_solids(spec) + hand_solids(*hand))
