"""Whether a camera sees the two blocks merged into one shape, from the truth (thesis §6.5, figure 6-4).

"When an occlusion occurs, the images of two objects merge into one" (§6.5).
This is the simulator's judge of that, for the tests and the experiments'
"occluded starts" count: each block's cube projected by the camera's true
lens, the convex hull of its corners, and the two hulls overlapping or
closer than ``TOUCH`` pixels (a global-threshold segmentation then sees one
blob).  It reads the truth, so it lives in ``sim/`` and no module sees it.
"""
from __future__ import annotations

import cv2
import numpy as np

#: Pixels: outlines this close count as one shape.  Chapter 5's wood segmentation (a 3×3 closing) joins
#: them up to about this far apart in the active cell's exact rendering: measured on seeds 0-297 (every
#: third), both cameras, every pair up to 2.25 px apart was one blob and every pair from 2.35 px two.
TOUCH = 2.3


def _hull(lens, corners: np.ndarray) -> np.ndarray | None:
    uv = lens.project(corners)
    if len(uv) == 0 or not np.isfinite(uv).all():
        return None
    return cv2.convexHull(uv.astype(np.float32))


def hulls(cell, camera: str) -> dict[str, np.ndarray | None]:
    """Each part's image outline (convex hull, px) in *camera* of a built cell, None if behind the camera.

    The parts' cubes are taken from ``World.solids()``, so a held block is where the hand has it.
    """
    lens = cell.devices.cameras[camera].lens
    corners: dict[str, list[np.ndarray]] = {n: [] for n in cell.world.parts}
    for s in cell.world.solids():
        if s.material == "wood" and s.owner in corners:
            corners[s.owner].append(s.corners())
    return {n: _hull(lens, np.concatenate(c)) if c else None for n, c in sorted(corners.items())}


def separation(cell, camera: str, a: str = "b1", b: str = "b2") -> float:
    """Pixels between the outlines of parts *a* and *b* in *camera* (0 where they overlap; inf if one is behind)."""
    h = hulls(cell, camera)
    ha, hb = h[a], h[b]
    if ha is None or hb is None:
        return float("inf")
    area, _ = cv2.intersectConvexConvex(ha, hb)
    if area > 0.0:
        return 0.0
    # two convex outlines: the nearest points are a vertex of one and the other's boundary
    d = min(abs(cv2.pointPolygonTest(hb, (float(x), float(y)), True)) for x, y in ha.reshape(-1, 2))
    return float(min(d, min(abs(cv2.pointPolygonTest(ha, (float(x), float(y)), True)) for x, y in hb.reshape(-1, 2))))


def merged(cell, camera: str, a: str = "b1", b: str = "b2") -> bool:
    """Whether *camera* sees parts *a* and *b* as one shape (their outlines overlap or touch)."""
    return separation(cell, camera, a, b) < TOUCH


def occluded_cameras(cell, cameras=("left", "right")) -> tuple[str, ...]:
    """The cameras of a built cell that see the first two blocks merged now."""
    return tuple(c for c in cameras if merged(cell, c))
