"""The values the triangles' modules pass one another (thesis §5.2, §5.3.1).

All in image space or motor space, as chapter 5's others are: each tip is a
point (x_L, x_R, y_L, y_R) — p = (x_L, x_R, y_L) and y_R, kept as the
fingertips' are — and J maps motor motions (m1, m2, m3) to changes of p.
Nothing here says where a triangle is in the world.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from somass.modules.stereo.views import Calibration


@dataclass(frozen=True)
class TrianglePair:
    """The two tips in both cameras: the hand's triangle's (tip down) and the table's (tip up)."""

    hand: tuple[float, float, float, float]      #: (x_L, x_R, y_L, y_R) pixels
    table: tuple[float, float, float, float]

    @property
    def error(self) -> np.ndarray:
        """(x_L, x_R, y_L, y_R) from the hand's tip to the table's: what the servo drives to zero."""
        return np.asarray(self.table, dtype=float) - np.asarray(self.hand, dtype=float)

    @property
    def image(self) -> np.ndarray:
        """The hand's tip (x_L, x_R, y_L, y_R): the point the hand is servoed by."""
        return np.asarray(self.hand, dtype=float)


@dataclass
class TriangleServo:
    """What ``align-triangles`` carries between its steps, and what it counted."""

    tips: TrianglePair
    cal: Calibration
    moves: int = 0               #: servo moves: horizontal ones and the halvings (not calibrate's)
    iterations: int = 0          #: "move above, then down half" cycles (§5.3.1: about eight)
    calibration_moves: int = 0
    #: the image error's length (p, pixels) after each move above, one per iteration
    errors: list[float] = field(default_factory=list)


__all__ = ["TrianglePair", "TriangleServo"]
