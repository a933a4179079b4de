"""Fixtures shared by chapter 6's tests: a context whose head and cameras offer nothing but their protocols.

The seam (docs/architecture.md §2) says a module learns about the world only through the device interfaces;
``strict`` makes any other member a module reaches for (a pose, a lens, the world) an ``AttributeError``.
"""
from __future__ import annotations

from typing import Callable

import pytest

from somass.context import Context
from somass.devices import Camera, CameraHead, Cell


class Only:
    """A device that offers only its protocol's members."""

    def __init__(self, device, protocol):
        self._device = device
        self._names = {n for n in dir(protocol) if not n.startswith("_")}

    def __getattr__(self, name):
        if name not in self._names:
            raise AttributeError(f"{name!r} is not part of the device protocol")
        return getattr(self._device, name)


def strict_context(c) -> Context:
    """A context on the built active cell *c* whose head and cameras offer only CameraHead and Camera."""
    dv = c.devices
    return Context(Cell(dv.clock, dv.hand, dv.gripper, heads={"adept": Only(dv.heads["adept"], CameraHead)},
                        cameras={n: Only(dv.cameras[n], Camera) for n in ("left", "right")},
                        carriers=dict(dv.carriers), primary="left", name="active"))


@pytest.fixture
def strict() -> Callable[..., Context]:
    """``strict(cell)``: the protocol-only context on a built active cell."""
    return strict_context
