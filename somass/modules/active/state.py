"""What the mating modules carry between them: the two blocks tracked in each camera, and J (thesis §6.6-§6.8, §7.5).

Everything is in image space or motor space, as in chapter 5: the block in
the hand and the block on the table are tracked per camera (§6.8), and J
maps the RTX's motor motions to the motion of the held block's centroid
(``calibrate-with-block``, §7.5: "simpler to find the block than the hand").
Nothing here says where anything is in the world.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from somass.modules.active.design import LEFT, RIGHT
from somass.modules.active.tracking import Track
from somass.modules.stereo.views import Calibration


@dataclass
class BlockServo:
    """The held block and the table block, tracked in each camera; J once calibrated; what was counted."""

    held: dict[str, Track]
    table: dict[str, Track]
    cal: Calibration | None = None
    moves: int = 0                   #: servo moves of the hand (each look-and-move, §6.9's "iterations")
    rotations: int = 0
    frames: int = 0                  #: full frames looked at
    window_frames: int = 0           #: window grabs (mate-blocks' 40 × 40)
    refinds: int = 0                 #: a target found again by a full-frame search (§3.6.1)
    #: (module, moves) of each servo to a goal (hand-move-above-approximate, -precise): §6.9's "3-4 moves"
    goals: list[tuple[str, int]] = field(default_factory=list)
    mate_frames: int = 0             #: window grabs mate-blocks made while the hand came down
    mate_time: float = 0.0           #: simulated seconds mate-blocks watched the gap
    log: list[str] = field(default_factory=list)

    def image(self) -> np.ndarray:
        """(x_L, x_R, y_L, y_R) of the held block's centroid."""
        lx, ly = self.held[LEFT].centroid
        rx, ry = self.held[RIGHT].centroid
        return np.array([lx, rx, ly, ry], dtype=float)

    def table_image(self) -> np.ndarray:
        lx, ly = self.table[LEFT].centroid
        rx, ry = self.table[RIGHT].centroid
        return np.array([lx, rx, ly, ry], dtype=float)
