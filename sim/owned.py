"""A :class:`somass.geometry.Transform` round an array the simulator has just made, without the copy.

``Transform(m)`` checks the shape and copies *m* into a read-only array of
its own, so that a caller's array can never change the location under it
(thesis §7.3).  The simulator makes a few new poses every physics step and
every frame (the hand where the arm has it, the fingers and palm on it), each
from an array it has just computed and hands to nobody else; copying those
was a measurable share of a step.  :func:`owned` makes the very Transform the
constructor would — a C-ordered 4×4 float64 array, read-only — from such an
array, so every result stays the same to the bit.
"""
from __future__ import annotations

import numpy as np

from somass.geometry import Transform


def owned(m: np.ndarray) -> Transform:
    """``Transform(m)`` for a fresh C-ordered 4×4 float64 array *m* nobody else holds (it is made read-only)."""
    if m.shape != (4, 4) or m.dtype != np.float64 or not m.flags.c_contiguous or not m.flags.owndata:
        return Transform(m)
    m.setflags(write=False)
    t = object.__new__(Transform)
    object.__setattr__(t, "matrix", m)
    return t


def compose(a: Transform, b: Transform) -> Transform:
    """``a @ b``, the same product, without the copy."""
    return owned(a.matrix @ b.matrix)
