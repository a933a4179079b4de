"""The values chapter 5's modules pass one another (thesis §5.2, §5.4, §7.4).

All of them are in image space or motor space: a point is p = (x_L, x_R, y_L)
(y_R is measured too, for the one-camera rotation, but is not part of p,
§5.2); a motion is m = (m1, m2, m3) in the RTX's own motor units.  None of
them says where anything is in the world.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from somass.registry import Handle
from somass.modules.stereo.design import CAMERAS, LEFT, RIGHT

#: (x, y) pixels in one camera
Pixel = tuple[float, float]


@dataclass(frozen=True)
class CameraTips:
    """The two fingertips in one camera, left and right by image x (pixels), and their apparent sizes."""

    left: Pixel
    right: Pixel
    left_size: float = 1.0      #: the left tip's apparent size (any unit; only the ratio counts)
    right_size: float = 1.0

    @property
    def mid(self) -> np.ndarray:
        """The image of the tool point: the point midway between the fingertips (§5.3.2), seen in perspective.

        The image of the midpoint of two points at depths Z1, Z2 is not the midpoint of their images but
        (u1 Z1 + u2 Z2) / (Z1 + Z2): with the hand across both views, one tip is some 30 mm nearer each
        camera than the other, and the plain midpoint is 0.8 px off, opposite ways in the two cameras (a
        millimetre of depth in p; stereo cell seeds 0-4).  The tips are the same size, so their apparent
        sizes s are as 1/Z: u = (u1 s2 + u2 s1) / (s1 + s2).
        """
        s1, s2 = float(self.left_size), float(self.right_size)
        a, b = np.asarray(self.left, dtype=float), np.asarray(self.right, dtype=float)
        if s1 <= 0.0 or s2 <= 0.0:
            return 0.5 * (a + b)
        return (a * s2 + b * s1) / (s1 + s2)

    @property
    def vector(self) -> np.ndarray:
        return np.asarray(self.right) - np.asarray(self.left)


@dataclass(frozen=True)
class StereoHand:
    """The hand in both cameras: its fingertips in each."""

    tips: dict[str, CameraTips]

    @property
    def image(self) -> np.ndarray:
        """(x_L, x_R, y_L, y_R) of the tool point."""
        lm, rm = self.tips[LEFT].mid, self.tips[RIGHT].mid
        return np.array([lm[0], rm[0], lm[1], rm[1]])

    @property
    def p(self) -> np.ndarray:
        """p = (x_L, x_R, y_L), equation 5.1's point representation."""
        return self.image[:3]


def point(left: Pixel, right: Pixel) -> np.ndarray:
    """(x_L, x_R, y_L, y_R) of a point seen at *left* and *right*."""
    return np.array([left[0], right[0], left[1], right[1]], dtype=float)


@dataclass(frozen=True, eq=False)
class BlockHandle(Handle):
    """An image-space handle on one block: where ``get-three-blocks`` saw it in each camera.

    Valid only while the cameras stay where they were (§7.4: the handles
    outlive the modules that made them only because the cameras never move).
    """

    index: int                       #: 1, 2, 3 left to right in both images
    seen: dict[str, Pixel]           #: camera -> the block's centroid (pixels)
    #: camera -> the centroids of all the blocks get-three-blocks saw, itself too: the layout a knocked camera
    #: shifts as a whole (find-block-stereo matches it)
    scene: dict[str, tuple[Pixel, ...]] = field(default_factory=dict)

    def __repr__(self) -> str:
        return f"<block {self.index} at " + ", ".join(f"{c} ({x:.0f}, {y:.0f})" for c, (x, y) in self.seen.items()) + ">"


@dataclass(frozen=True)
class Calibration:
    """``calibrate``'s estimate of equation 5.6, with what it was made from (for display, §5.2).

    ``moves`` are the motor motions (rows, m1..m3 units) and ``vectors`` the
    image changes they produced (rows, (x_L, x_R, y_L, y_R) pixels); J maps
    a motor motion to the change of p, ``full`` to the change of all four.
    """

    J: np.ndarray            #: 3x3, p = J m
    full: np.ndarray         #: 4x3, (x_L, x_R, y_L, y_R) = full m
    moves: np.ndarray        #: 3x3 (4x3 after calibrate's fourth move)
    vectors: np.ndarray      #: 3x4 (or 4x4)
    condition: float         #: of the observed image motions, each scaled to unit length

    @property
    def Jinv(self) -> np.ndarray:
        return np.linalg.inv(self.J)

    def plane(self, camera: str) -> np.ndarray:
        """The 2x2 map from a horizontal motor motion (m1, m2) to that camera's image (x, y)."""
        rows = (0, 2) if camera == LEFT else (1, 3)
        return self.full[list(rows), :2]

    def lean(self, camera: str) -> float:
        """Degrees between the image of an m3 motion and the image vertical in *camera* (§7.4)."""
        rows = (0, 2) if camera == LEFT else (1, 3)
        dx, dy = self.full[rows[0], 2], self.full[rows[1], 2]
        return float(np.degrees(np.arctan2(abs(dx), abs(dy))))

    def as_dict(self) -> dict:
        return {"J": self.J.round(4).tolist(), "moves": self.moves.round(4).tolist(),
                "vectors": self.vectors.round(3).tolist(), "condition": round(self.condition, 3)}


@dataclass
class StereoServo:
    """What ``pick`` carries between its steps, and what it counted."""

    hand: StereoHand
    cal: Calibration
    #: where J comes from and what a move seen does to it (a ``somass.modules.stereo.jacobian`` strategy)
    jacobian: Any = None
    moves: int = 0                 #: servo moves (hand-move-above-stereo and the halvings)
    calibration_moves: int = 0     #: calibrate's moves in this pick (0 with stored matrices)
    rotations: int = 0
    #: hand-move-above-stereo's "no movement": a move under this share of the image error (``servo.SETTLE_*``)
    settle: float = 0.03
    #: hand-move-above-stereo looks again after its "no movement" and goes on until a look asks for under a pixel
    #: (the last one of a pick: what follows is blind; ``servo.CHECK_PX``)
    verify: bool = False
    #: the last image error (x_L, x_R, y_L, y_R) hand-move-above-stereo saw, block minus hand
    error: np.ndarray | None = None
    log: list[str] = field(default_factory=list)


__all__ = ["CAMERAS", "CameraTips", "StereoHand", "BlockHandle", "Calibration", "StereoServo", "point"]
