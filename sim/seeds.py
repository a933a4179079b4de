"""Named, independent random streams from one seed (docs/architecture.md §5: same seed, same run).

Each concern of the cell (part disturbances, part tolerances, robot errors,
camera placement, sensor noise, …) draws from its own stream, so adding a draw
to one never shifts the numbers of another.
"""
from __future__ import annotations

import zlib

import numpy as np


def stream(seed: int, name: str) -> np.random.Generator:
    """The generator for concern *name* in the run with *seed*."""
    return np.random.default_rng([int(seed) & 0xFFFFFFFF, zlib.crc32(name.encode("utf-8"))])
