"""Chapter 5's calibration loop: three small motor moves, each seen in both cameras, give J (thesis §5.2, eq. 5.6).

"J could be approximated sufficiently by measuring the result of a sequence
of independent small motions of each of the motors m1, m2, m3 and noting the
resultant changes in p" (§5.2).  ``calibrate`` (the fingertips),
``calibrate-with-triangle`` (the triangle's tip, §5.3.1) and
``calibrate-with-block`` (the held block, appendix A: "same as calibrate but
use block in hand instead of the hand") differ only in what they look at and
how they move, so the loop is here once and each passes its *look*.

Each move must shift the image by at least ``MIN_SHIFT`` pixels, else it is
doubled and made again, at most ``MAX_DOUBLINGS`` times; the three image
motions must be independent (:func:`somass.modules.stereo.calibrate.estimate`).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from somass.registry import ModuleFailure

MIN_SHIFT = 10.0       #: pixels each calibration move must shift the hand's image by (§5.2's "small motions")
MAX_DOUBLINGS = 2      #: a move too small to see is doubled at most this many times

#: ``look(dm)``: the image point p (x_L, x_R, y_L, y_R) of the reference after the motor move *dm* was made
Look = Callable[[np.ndarray], np.ndarray]
#: ``move(dm)``: make the motor move *dm* (m1, m2 in degrees, m3 in mm)
Move = Callable[[np.ndarray], None]


@dataclass(frozen=True)
class Measured:
    """The three moves that showed (rows), the image changes they made (rows), and how many moves were made."""

    moves: np.ndarray
    vectors: np.ndarray
    made: int


def measure(name: str, start, steps, move: Move, look: Look) -> Measured:
    """Move each motor by its *steps* entry (doubled while it shows under ``MIN_SHIFT`` px) and note the change.

    *start* is the reference's image point before the first move; *name* is the module that fails when a
    move does not show after ``MAX_DOUBLINGS`` doublings.
    """
    p = np.asarray(start, dtype=float)
    moves, vectors = [], []
    made = 0
    dp = np.zeros(3)
    for axis, first in enumerate(steps):
        step = float(first)
        for _ in range(MAX_DOUBLINGS + 1):
            dm = np.zeros(3)
            dm[axis] = step
            move(dm)
            made += 1
            q = np.asarray(look(dm), dtype=float)
            dp, p = q - p, q
            if float(np.linalg.norm(dp[:3])) >= MIN_SHIFT:
                break
            step *= 2.0
        else:
            raise ModuleFailure(name, f"moving motor m{axis + 1} by {step / 2:g} showed only "
                                      f"{np.linalg.norm(dp[:3]):.1f} px in the images")
        moves.append(dm)
        vectors.append(dp)
    return Measured(np.array(moves), np.array(vectors), made)

