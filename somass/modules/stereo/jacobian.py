"""Where the servo's J comes from, and whether it changes on the run (thesis §5.2, §5.3, §5.7, §9.2).

Three strategies, each a value ``pick`` is handed (a module parameter: the
experiment chooses, ``pick`` and the servo modules only ask it):

* :class:`Once` — "an initial sequence of three movements to serve in
  calculating a value of J used in subsequent control" (§5.2): ``calibrate``
  at the start of each pick, J never touched again in that pick;
* :class:`Broyden` — "the calibration matrix can be updated on the run"
  (§9.2): ``calibrate`` at the start of each pick, then every move the hand
  makes that shifts its image by more than ``min_update_px`` corrects J along
  that move (Broyden's rank-one update, :func:`~somass.modules.stereo.calibrate.updated`);
  the halving descent's own motion becomes J's m3 column there;
* :class:`Grid` — Domingo's stored matrices (§5.7): a calibration pass over
  a grid of the working volume before the run (``calibrate-grid``) stores one
  J per node; a pick makes no calibration moves, and each servo step uses the
  J interpolated (trilinearly) at where the controller believes the hand is.
  The stored matrices are valid for one camera placement only (§9.2): a
  bumped camera makes them stale, and nothing here notices.

:class:`JacobianGrid` holds the stored matrices and checks Domingo's
smoothness rule ("any element of the matrix must not change more than 10 %
from one point to an adjacent one"), read per column: an element's change
between neighbours is measured against that column's length (the image motion
one motor makes), since an element near zero changes by more than 10 % of
itself on any grid.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from somass.modules.stereo.calibrate import updated
from somass.modules.stereo.views import Calibration
from somass.registry import Handle

#: pixels: a move that shifted the hand's image less than this does not correct J (a pixel of centroid noise
#: or the backlash would be taken for the map)
MIN_UPDATE_PX = 10.0
#: A move whose image change differs from J's prediction by more than this share of the prediction does not
#: correct J: no map that served the last move is that wrong; what the move showed is something else (a large
#: rotation's landing error, §5.6, a tip tracked wrongly, a knocked camera).  On stereo-cell seed 2 an update
#: from such a move turned J's m2 column round (x_R -17 px/° where the truth was +5) and the servo
#: settled 20 mm off the block.
MAX_SURPRISE = 0.5
#: Domingo's rule (§5.7): no element changes by more than this share between adjacent grid nodes
SMOOTHNESS = 0.10


@runtime_checkable
class JacobianStrategy(Protocol):
    """How a pick gets J, and what a move it saw does to J."""

    name: str

    @property
    def calibrates(self) -> bool:
        """Does each pick run ``calibrate`` (three moves) for its J?"""

    def at(self, cal: Calibration | None, arm) -> Calibration:
        """The J to use with the *arm*'s hand where it is now (only the grid asks the controller where that is)."""

    def seen(self, cal: Calibration, move, change) -> Calibration:
        """J after a motor *move* that changed the image (x_L, x_R, y_L, y_R) by *change*."""


@dataclass(frozen=True)
class Once:
    """One J per pick, from ``calibrate``'s three moves (§5.2, §5.3)."""

    name: str = "once"

    @property
    def calibrates(self) -> bool:
        return True

    def at(self, cal: Calibration | None, arm) -> Calibration:
        if cal is None:
            raise ValueError(f"the {self.name} strategy needs calibrate's J first")
        return cal

    def seen(self, cal: Calibration, move, change) -> Calibration:
        return cal


@dataclass(frozen=True)
class Broyden:
    """J from ``calibrate``, corrected by every move seen (§9.2)."""

    name: str = "broyden"
    min_update_px: float = MIN_UPDATE_PX
    max_surprise: float = MAX_SURPRISE

    @property
    def calibrates(self) -> bool:
        return True

    def at(self, cal: Calibration | None, arm) -> Calibration:
        if cal is None:
            raise ValueError(f"the {self.name} strategy needs calibrate's J first")
        return cal

    def seen(self, cal: Calibration, move, change) -> Calibration:
        c = np.asarray(change, dtype=float)
        if float(np.linalg.norm(c[:3])) <= self.min_update_px:
            return cal
        want = cal.full @ np.asarray(move, dtype=float)
        if float(np.linalg.norm((c - want)[:3])) > self.max_surprise * float(np.linalg.norm(want[:3])):
            return cal
        return updated(cal, move, change)


@dataclass(frozen=True, eq=False)
class JacobianGrid(Handle):
    """Domingo's store (§5.7): J (4×3, ``Calibration.full``) at each node of a regular grid.

    ``axes`` are the grid's x, y, z coordinates (mm, as the arm's controller
    reaches them by its own kinematics); ``full[i, j, k]`` the 4×3 map made
    at node (i, j, k); ``moves`` the calibration moves the pass made.
    """

    axes: tuple[np.ndarray, np.ndarray, np.ndarray]
    full: np.ndarray                    #: (nx, ny, nz, 4, 3)
    condition: np.ndarray               #: (nx, ny, nz)
    moves: int

    @property
    def count(self) -> int:
        return int(np.prod(self.full.shape[:3]))

    def rough(self) -> list[tuple[tuple[int, int, int], tuple[int, int, int], float]]:
        """Adjacent node pairs where an element changes by more than :data:`SMOOTHNESS` (per column)."""
        out = []
        f = self.full
        scale = np.linalg.norm(f[..., :3, :], axis=-2)          # (nx, ny, nz, 3): each column's length
        for axis in range(3):
            a = [slice(None)] * 3
            b = [slice(None)] * 3
            a[axis], b[axis] = slice(0, -1), slice(1, None)
            d = np.abs(f[tuple(a)][..., :3, :] - f[tuple(b)][..., :3, :])
            s = np.minimum(scale[tuple(a)], scale[tuple(b)])[..., None, :]
            worst = (d / s).max(axis=(-2, -1))
            for idx in zip(*np.nonzero(worst > SMOOTHNESS)):
                i0 = (int(idx[0]), int(idx[1]), int(idx[2]))
                i1 = tuple(v + (1 if k == axis else 0) for k, v in enumerate(i0))
                out.append((i0, (i1[0], i1[1], i1[2]), float(worst[idx])))
        return out

    def smooth_share(self) -> float:
        """The share of adjacent node pairs that keep Domingo's 10 % rule."""
        n = self.full.shape[:3]
        pairs = sum((n[a] - 1) * int(np.prod(n)) // n[a] for a in range(3))
        return 1.0 - len(self.rough()) / pairs if pairs else 1.0

    def interpolate(self, where) -> np.ndarray:
        """The 4×3 map at *where*, trilinear between the eight nodes around it (clamped to the grid)."""
        w = np.asarray(where, dtype=float)[:3]
        idx, frac = [], []
        for ax, v in zip(self.axes, w):
            if len(ax) == 1:
                idx.append(0)
                frac.append(0.0)
                continue
            i = int(np.clip(np.searchsorted(ax, v) - 1, 0, len(ax) - 2))
            t = float(np.clip((v - ax[i]) / (ax[i + 1] - ax[i]), 0.0, 1.0))
            idx.append(i)
            frac.append(t)
        out = np.zeros((4, 3))
        for di in (0, 1):
            for dj in (0, 1):
                for dk in (0, 1):
                    wt = ((frac[0] if di else 1 - frac[0]) * (frac[1] if dj else 1 - frac[1])
                          * (frac[2] if dk else 1 - frac[2]))
                    if wt == 0.0:
                        continue
                    i = min(idx[0] + di, self.full.shape[0] - 1)
                    j = min(idx[1] + dj, self.full.shape[1] - 1)
                    k = min(idx[2] + dk, self.full.shape[2] - 1)
                    out += wt * self.full[i, j, k]
        return out


@dataclass(frozen=True)
class Grid:
    """J interpolated from Domingo's stored matrices at each step (§5.7); no calibration per pick."""

    store: JacobianGrid
    name: str = "grid"

    @property
    def calibrates(self) -> bool:
        return False

    def at(self, cal: Calibration | None, arm) -> Calibration:
        # §5.7: the stored matrices are indexed by grid co-ordinates, reached by approximate kinematics; the
        # controller's belief of where the tool point is indexes them here
        full = self.store.interpolate(arm.here().position)
        moves = np.eye(3)
        vectors = full.T.copy()
        c = float(np.linalg.cond(full[:3] / np.linalg.norm(full[:3], axis=0)))
        return Calibration(full[:3].copy(), full, moves, vectors, c)

    def seen(self, cal: Calibration, move, change) -> Calibration:
        return cal


STRATEGIES = ("once", "broyden", "grid")


__all__ = ["JacobianStrategy", "Once", "Broyden", "Grid", "JacobianGrid", "STRATEGIES", "SMOOTHNESS"]
