"""What the world shows a camera: oriented boxes with a material (docs/architecture.md §6).

The physics (``sim.world``) owns the truth; the renderer (``sim.render``)
only ever sees a list of :class:`Solid` returned by ``World.solids()``.  That
list is the whole contract between the two: every part cube, the hand, the
fingers and fingertips, the hand marker, the sweeping edge, the regrasp table,
the camera robot when in view.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

from somass.geometry import Transform

#: Materials the renderer knows.  Wood is mid-grey with a large variance and
#: grain; the cloth is dark and even; the hand is black with white fingertips
#: and a brightly coloured marker (thesis §4.3, §4.5, §4.6).
MATERIALS = ("wood", "hand", "finger", "fingertip", "marker", "edge", "regrasp", "robot", "white")

# Corner order of a box: bit 0 → +x, bit 1 → +y, bit 2 → +z.
_SIGNS = np.array([[(i >> 0) & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=float) * 2.0 - 1.0


@dataclass(frozen=True, eq=False)
class Solid:
    """An oriented box: centre pose, full size (mm), material, and who it belongs to."""

    pose: Transform
    size: tuple[float, float, float]
    material: str
    owner: str = ""

    def corners(self) -> np.ndarray:
        """The eight corners (8×3, mm, world frame); index bit 0 = +x, bit 1 = +y, bit 2 = +z."""
        half = np.asarray(self.size, dtype=float) / 2.0
        local = _SIGNS * half
        m = self.pose.matrix
        return local @ m[:3, :3].T + m[:3, 3]


#: How many parts' cube lists :class:`CubeSolids` remembers before it starts again (a cell has a few dozen).
CUBE_CACHE = 256


class CubeSolids:
    """The wood cubes of parts as solids, remembered per part and pose.

    A camera grabs thousands of frames while most parts lie still; making
    their cubes' poses afresh each frame was a fifth of the rendering cost.
    The cached solids are the very ones the first call made (a solid is
    immutable), so a frame is the same to the bit.
    """

    def __init__(self) -> None:
        self._cache: dict[tuple, list[Solid]] = {}

    def of(self, part, pose: Transform | None = None) -> list[Solid]:
        """The solids of *part*'s cubes (a :class:`sim.part.Part`) at *pose*, or where it lies when None.

        A lying part is looked up by its x, y, z and yaw, so its pose is not
        even made unless it has moved; a pose given is looked up by its matrix.
        """
        where = struct.pack("4d", part.x, part.y, part.z, part.yaw) if pose is None else pose.matrix.tobytes()
        key = (part.name, tuple(part.cells), float(part.cube), where)   # bytes: -0.0 is not 0.0 here
        got = self._cache.get(key)
        if got is None:
            if len(self._cache) >= CUBE_CACHE:
                self._cache.clear()
            base = part.pose if pose is None else pose
            s = part.cube
            got = self._cache[key] = [Solid(base @ Transform.trans(s * i, s * j, s * k), (s, s, s), "wood", part.name)
                                      for (i, j, k) in part.cells]
        return got
