"""A pinhole camera: pose, intrinsics K and image size (thesis §4.3, §4.4.3; docs/architecture.md §6).

The thesis's camera is a Sony DXC-101P with a 16 mm lens: about 900 px of
focal length at 512×512.  Its pose is never known to the software (§4.4,
"without referring to robot, part, or camera coordinates"), so this file lives
in ``sim/`` and nothing in ``somass/`` sees it.

Frames follow OpenCV: in the camera frame x points right, y down and z along
the line of sight; :attr:`PinholeCamera.pose` maps camera coordinates to the
world (the assembly robot's base frame, z up, table top at z = 0).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np

from somass.geometry import Transform

#: Nothing nearer the lens than this (mm) is drawn: it would project badly.
NEAR = 10.0


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> Transform:
    """The camera-to-world pose of a camera at *eye* looking at *target*, with no roll.

    Camera x (image right) is horizontal; camera y (image down) points as far
    downwards as the line of sight allows.
    """
    eye = np.asarray(eye, dtype=float)
    z = np.asarray(target, dtype=float) - eye
    n = np.linalg.norm(z)
    if n == 0:
        raise ValueError("look_at: the eye is at the target")
    z /= n
    x = np.cross(z, np.asarray(up, dtype=float))
    if np.linalg.norm(x) < 1e-9:          # looking straight down (or up): pick +x as image right
        x = np.array([1.0, 0.0, 0.0]) - z * z[0]
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, z, eye
    return Transform(m)


def sight(heading: float, pitch: float) -> np.ndarray:
    """The unit line of sight for a *heading* (degrees from +x, anticlockwise) and a *pitch* (degrees below horizontal)."""
    h, p = math.radians(heading), math.radians(pitch)
    return np.array([math.cos(p) * math.cos(h), math.cos(p) * math.sin(h), -math.sin(p)])


def aimed(target, distance: float, heading: float, pitch: float) -> Transform:
    """The pose of a camera *distance* mm from *target* along a line of sight (§4.7's set-up ranges)."""
    t = np.asarray(target, dtype=float)
    return look_at(t - distance * sight(heading, pitch), t)


@dataclass(frozen=True, eq=False)
class PinholeCamera:
    """An ideal pinhole camera (no lens distortion).

    ``pose`` is camera-to-world; ``focal`` in pixels (square pixels);
    ``size`` is (width, height); the principal point defaults to the centre.
    """

    pose: Transform
    focal: float
    size: tuple[int, int]
    centre: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        w, h = self.size
        if w <= 0 or h <= 0 or self.focal <= 0:
            raise ValueError(f"a camera needs a positive size and focal length, not {self.size}, {self.focal}")
        if self.centre is None:
            object.__setattr__(self, "centre", ((w - 1) / 2.0, (h - 1) / 2.0))
        # world -> camera, as OpenCV wants it (cached: the pose is immutable)
        inv = self.pose.inverse().matrix
        rvec, _ = cv2.Rodrigues(np.ascontiguousarray(inv[:3, :3]))
        object.__setattr__(self, "_rvec", rvec)
        object.__setattr__(self, "_tvec", np.ascontiguousarray(inv[:3, 3]).reshape(3, 1))
        object.__setattr__(self, "_w2c", inv)

    # --- intrinsics ---------------------------------------------------------
    @property
    def K(self) -> np.ndarray:
        """The 3×3 intrinsic matrix."""
        cx, cy = self.centre
        return np.array([[self.focal, 0.0, cx], [0.0, self.focal, cy], [0.0, 0.0, 1.0]])

    @property
    def position(self) -> np.ndarray:
        """The optical centre in the world (mm)."""
        return self.pose.matrix[:3, 3].copy()

    @property
    def forward(self) -> np.ndarray:
        """The line of sight (unit vector, world)."""
        return self.pose.matrix[:3, 2].copy()

    def moved(self, pose: Transform) -> "PinholeCamera":
        """The same camera at another pose."""
        return replace(self, pose=pose)

    def window(self, x: int, y: int, w: int, h: int) -> "PinholeCamera":
        """The camera that sees only the window (x, y, w, h) of this one's image (a shifted principal point).

        It shares this camera's pose and so its world-to-camera transform:
        computing that again (an inverse and a Rodrigues) would cost more than
        rendering a small window.
        """
        cx, cy = self.centre
        w, h = int(w), int(h)
        if w <= 0 or h <= 0:
            raise ValueError(f"a camera needs a positive size and focal length, not {(w, h)}, {self.focal}")
        cam = object.__new__(PinholeCamera)
        for name, value in (("pose", self.pose), ("focal", self.focal), ("size", (w, h)), ("centre", (cx - x, cy - y)),
                            ("_rvec", self._rvec), ("_tvec", self._tvec), ("_w2c", self._w2c)):
            object.__setattr__(cam, name, value)
        return cam

    # --- geometry -----------------------------------------------------------
    def to_camera(self, points) -> np.ndarray:
        """World points (N×3) in the camera frame (N×3)."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        m = self._w2c
        return p @ m[:3, :3].T + m[:3, 3]

    def depth(self, points) -> np.ndarray:
        """Distance of world points along the line of sight (mm); ≤ 0 is behind the camera."""
        return self.to_camera(points)[:, 2]

    def project(self, points) -> np.ndarray:
        """Pixel coordinates (N×2, float) of world points, by ``cv2.projectPoints``.

        Points behind the camera come out as NaN rather than as mirrored garbage.
        """
        p = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))
        if len(p) == 0:
            return np.empty((0, 2))
        uv, _ = cv2.projectPoints(p, self._rvec, self._tvec, self.K, None)
        uv = uv.reshape(-1, 2)
        behind = self.depth(p) <= NEAR
        if behind.any():
            uv[behind] = np.nan
        return uv

    def project_fast(self, points) -> np.ndarray:
        """The same projection as :meth:`project`, in numpy, for the renderer's inner loop.

        ``cv2.projectPoints`` computes its Jacobian on every call from Python
        (most of its cost); with no lens distortion the pinhole is three lines.
        ``tests/test_camera.py`` checks the two agree.
        """
        pc = self.to_camera(points)
        z = pc[:, 2]
        cx, cy = self.centre
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = np.empty((len(pc), 2))
            uv[:, 0] = self.focal * pc[:, 0] / z + cx
            uv[:, 1] = self.focal * pc[:, 1] / z + cy
        uv[z <= NEAR] = np.nan
        return uv

    def ray(self, u: float, v: float) -> np.ndarray:
        """The unit world direction through pixel (u, v)."""
        cx, cy = self.centre
        d = np.array([(u - cx) / self.focal, (v - cy) / self.focal, 1.0])
        d = self.pose.matrix[:3, :3] @ d
        return d / np.linalg.norm(d)

    def on_table(self, u: float, v: float, z: float = 0.0) -> np.ndarray | None:
        """Where the ray through pixel (u, v) meets the plane at height *z*, or None if it does not."""
        d = self.ray(u, v)
        c = self.position
        if d[2] >= -1e-12:
            return None
        t = (z - c[2]) / d[2]
        return c + t * d if t > 0 else None

    def sees(self, point, margin: float = 0.0) -> bool:
        """Whether a world point projects inside the image (with *margin* px to spare)."""
        uv = self.project([point])[0]
        w, h = self.size
        return bool(np.all(np.isfinite(uv)) and margin <= uv[0] <= w - 1 - margin and margin <= uv[1] <= h - 1 - margin)
