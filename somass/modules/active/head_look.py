"""Where the target is in each of the head's cameras: the aggregate of the wooden shapes (thesis §6.8).

"To track an object while a motion occurs (either the camera head motion or
the motion of the hand), we use the centroid of the object or the
aggregation of them if more than one object is involved" (§6.8).  The head's
ground motions keep *the aggregate* in view: every wooden shape a camera
sees (the blocks on the table, the block in the hand), its centroid weighted
by area.  The wood is chapter 5's (``somass.modules.stereo.seeing``, reused:
the blocks are the same).  A picture-level routine on frames the caller
grabbed through the devices; it moves nothing.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from somass.modules.active.head_design import CAMERAS
from somass.modules.stereo.seeing import wood_blobs


@dataclass(frozen=True)
class Sight:
    """What one camera sees of the target: the aggregate centroid (px), its area (px²), the number of shapes."""

    centroid: tuple[float, float]
    area: float
    shapes: int


@dataclass(frozen=True)
class Look:
    """Both cameras' sights (None where a camera sees no wood) and the image size."""

    sights: dict[str, Sight | None]
    size: tuple[int, int]

    @property
    def seen(self) -> list[Sight]:
        return [s for s in self.sights.values() if s is not None]

    def error(self) -> np.ndarray | None:
        """The mean over the cameras that see it of the target's offset from the image centre (px), or None."""
        seen = self.seen
        if not seen:
            return None
        w, h = self.size
        c = np.array([(w - 1) / 2.0, (h - 1) / 2.0])
        return np.mean([np.asarray(s.centroid) - c for s in seen], axis=0)

    def area(self) -> float:
        """The mean area of the target over the cameras that see it (px²); 0 if none does."""
        seen = self.seen
        return float(np.mean([s.area for s in seen])) if seen else 0.0


def sight(bgr: np.ndarray) -> Sight | None:
    """The aggregate of the wooden shapes in a colour frame, or None if there is none."""
    blobs = wood_blobs(bgr)
    if not blobs:
        return None
    a = np.array([b.area for b in blobs], dtype=float)
    c = np.array([b.centroid for b in blobs], dtype=float)
    m = (a[:, None] * c).sum(axis=0) / a.sum()
    return Sight((float(m[0]), float(m[1])), float(a.sum()), len(blobs))


class Focus(Protocol):
    """What the head is to keep in view: where it is in one camera's colour frame, or None if not there.

    A module that wants the head on something else than the aggregate (the
    block in the hand, the shape most like the last one, §6.8) passes its own
    to ``head-centre-on``.
    """

    def locate(self, camera: str, bgr: np.ndarray) -> Sight | None: ...


@dataclass(frozen=True)
class Aggregate:
    """The default focus: every wooden shape, their area-weighted centroid (§6.8)."""

    def locate(self, camera: str, bgr: np.ndarray) -> Sight | None:
        return sight(bgr)


def look(ctx, cameras=CAMERAS, focus: Focus | None = None) -> Look:
    """Grab a colour frame from each of *cameras* and see the target (*focus*, or the aggregate) in each."""
    f = focus if focus is not None else Aggregate()
    sights: dict[str, Sight | None] = {}
    size = None
    for name in cameras:
        cam = ctx.camera(name)
        size = tuple(cam.size)
        sights[name] = f.locate(name, cam.grab(colour=True))
    return Look(sights, size)   # type: ignore[arg-type]
