"""Flat convex plates (the white card triangles of thesis §5.3.1, figure 5-2), drawn with a per-pixel depth test.

The renderer (``sim.render``) draws oriented boxes far to near, face by face.
A triangle is not a box, and a painter's order by face centre is not proved
right for a large thin card beside small boxes (the hand's triangle passes in
front of, behind and just above the one on the table).  So a plate is drawn
after the boxes, pixel by pixel where its own depth is nearer than every
box's and every other plate's: along the ray through each pixel of the
plate's image, the plate's depth is the ray's meeting with its plane, and a
box's is its entry by slabs.  The boxes were painted already; a plate
overwrites them only where it is in front, so the frame is right where
plates and boxes overlap in depth (``tests/stereo/test_triangles.py`` checks
it against a ray-cast reference).

A plate is a card of no thickness, seen from either side, lit by the lamp on
the side the camera sees (Lambert, as a box's face is), anti-aliased on its
outline (by supersampling, unbiased: the tips are found by the cards' edges).  It casts no shadow (its shadow would fall on the black cloth, where
nothing white is looked for) and is not in the physics: nothing touches it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import cv2
import numpy as np

_SHIFT = 4                    # fixed-point bits for sub-pixel vertices, as sim.render's
_ONE = float(1 << _SHIFT)
SUPER = 8                     #: samples per pixel side of a plate's coverage


@dataclass(frozen=True, eq=False)
class Plate:
    """A flat convex polygon: its corners in the world (mm, in order round it), a material, who it belongs to."""

    vertices: tuple[tuple[float, float, float], ...]
    material: str = "white"
    owner: str = ""

    def __post_init__(self) -> None:
        v = self.points
        if v.ndim != 2 or v.shape[1] != 3 or len(v) < 3:
            raise ValueError(f"a plate has three or more corners (x, y, z), not {v.shape}")
        n = np.cross(v[1] - v[0], v[2] - v[0])
        if np.linalg.norm(n) < 1e-9:
            raise ValueError("a plate's first three corners lie on a line")
        off = (v - v[0]) @ (n / np.linalg.norm(n))
        if np.abs(off).max() > 1e-6 * max(1.0, float(np.abs(v).max())):
            raise ValueError("a plate's corners are not in one plane")

    @property
    def points(self) -> np.ndarray:
        return np.asarray(self.vertices, dtype=float)

    @property
    def normal(self) -> np.ndarray:
        """The unit normal, right-handed about the corners' order."""
        v = self.points
        n = np.cross(v[1] - v[0], v[2] - v[0])
        return n / np.linalg.norm(n)

    def hit(self, origin, dirs: np.ndarray) -> np.ndarray:
        """The ray parameter t where origin + t·dirs meets the plate (inf where it misses it, or behind)."""
        v, n = self.points, self.normal
        o = np.asarray(origin, dtype=float)
        den = dirs @ n
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((v[0] - o) @ n) / den
        p = o + t[:, None] * dirs
        inside = np.isfinite(t) & (t > 0)
        for i in range(len(v)):
            a, b = v[i], v[(i + 1) % len(v)]
            inside &= (np.cross(b - a, p - a) @ n) >= 0.0
        return np.where(inside, t, np.inf)


def box_depth(origin, dirs: np.ndarray, boxes: Sequence) -> np.ndarray:
    """The ray parameter of the nearest box entry along each ray (inf where none is hit), by slabs."""
    o = np.asarray(origin, dtype=float)
    best = np.full(len(dirs), np.inf)
    for s in boxes:
        m = s.pose.matrix
        rot, c = m[:3, :3], m[:3, 3]
        ol = (o - c) @ rot
        dl = dirs @ rot
        half = np.asarray(s.size, dtype=float) / 2.0
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (-half - ol) / dl
            t2 = (half - ol) / dl
        lo = np.where(np.isnan(t1), -np.inf, np.minimum(t1, t2)).max(axis=1)
        hi = np.where(np.isnan(t2), np.inf, np.maximum(t1, t2)).min(axis=1)
        # a ray parallel to a slab it lies outside of misses the box
        outside = ((np.abs(dl) < 1e-12) & (np.abs(ol) > half)).any(axis=1)
        t = np.where(lo > 0, lo, hi)                      # from inside a box, its far side
        hit = (lo <= hi) & (hi > 0) & ~outside & (t < best)
        best[hit] = t[hit]
    return best


def rays(cam, x0: int, y0: int, x1: int, y1: int) -> tuple[np.ndarray, np.ndarray]:
    """The camera's centre and the world directions through pixels x0..x1-1, y0..y1-1 (rows first; z = 1 in the camera)."""
    us, vs = np.meshgrid(np.arange(x0, x1, dtype=float), np.arange(y0, y1, dtype=float))
    cx, cy = cam.centre
    d = np.stack([(us - cx) / cam.focal, (vs - cy) / cam.focal, np.ones_like(us)], -1).reshape(-1, 3)
    rot = cam.pose.matrix[:3, :3]
    return np.asarray(cam.pose.matrix[:3, 3], dtype=float), d @ rot.T


def inset(poly: np.ndarray, d: float) -> np.ndarray:
    """The convex polygon *poly* (N×2) with every edge moved *d* inwards (the corners where the moved edges meet)."""
    p = np.asarray(poly, dtype=float)
    n = len(p)
    e = np.roll(p, -1, axis=0) - p
    area2 = float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))
    inward = np.stack([-e[:, 1], e[:, 0]], axis=1) * (1.0 if area2 > 0 else -1.0)
    inward /= np.maximum(np.linalg.norm(inward, axis=1, keepdims=True), 1e-12)
    a = p + d * inward                       # a point on each moved edge
    out = np.empty_like(p)
    for i in range(n):
        j = (i - 1) % n                      # the edges before and after corner i
        m = np.array([e[j], -e[i]]).T
        if abs(np.linalg.det(m)) < 1e-12:
            out[i] = p[i] + d * inward[i]
            continue
        t = np.linalg.solve(m, a[i] - a[j])
        out[i] = a[j] + t[0] * e[j]
    return out


def _coverage(uv: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Each pixel's share (0..1) inside the polygon *uv* (pixels, pixel centres at integers), by supersampling.

    OpenCV's anti-aliased fill grows a polygon by about half a pixel all
    round; a card's tip found by its edges would be a pixel or two off, so
    the share is counted on :data:`SUPER` × :data:`SUPER` samples per pixel.
    """
    h, w = shape
    canvas = np.zeros((h * SUPER, w * SUPER), np.uint8)
    # OpenCV's fill takes in the samples on the outline too: about half a sample more all round, so the
    # outline is drawn half a sample inside
    poly = np.rint(inset(SUPER * (np.asarray(uv, dtype=float) + 0.5) - 0.5, 0.5) * _ONE).astype(np.int32)
    cv2.fillConvexPoly(canvas, poly, 255, cv2.LINE_8, _SHIFT)
    return cv2.resize(canvas, (w, h), interpolation=cv2.INTER_AREA).astype(np.float32) / 255.0


def draw(cam, plates: Sequence[Plate], boxes: Sequence, img: np.ndarray, mask: np.ndarray, albedo: dict,
         lamp, gain: float, vignette: np.ndarray, x0: int = 0, y0: int = 0) -> int:
    """Paint *plates* over a frame where the *boxes* were drawn already; returns the pixels painted.

    *img* is the frame (or the window at x0, y0 of the full sensor) before
    noise, *mask* the wood mask the grain is applied through (cleared where a
    plate covers wood), *albedo* material -> BGR, *gain* the sensor's gain and
    *vignette* the full sensor's vignetting factors.
    """
    hh, ww = img.shape[:2]
    ch = 1 if img.ndim == 2 else img.shape[2]
    uv = [cam.project_fast(p.points) for p in plates]
    keep = [i for i, u in enumerate(uv) if np.isfinite(u).all()
            and u[:, 0].max() >= -1 and u[:, 1].max() >= -1 and u[:, 0].min() <= ww and u[:, 1].min() <= hh]
    if not keep:
        return 0
    allv = np.concatenate([uv[i] for i in keep])
    bx0, by0 = (int(max(np.floor(v) - 1, 0)) for v in allv.min(axis=0))
    bx1, by1 = int(min(np.ceil(allv[:, 0].max()) + 2, ww)), int(min(np.ceil(allv[:, 1].max()) + 2, hh))
    if bx1 <= bx0 or by1 <= by0:
        return 0
    origin, d = rays(cam, bx0, by0, bx1, by1)
    shape = (by1 - by0, bx1 - bx0)
    near = box_depth(origin, d, boxes).reshape(shape)
    depth = [plates[i].hit(origin, d).reshape(shape) for i in keep]
    win = (slice(by0, by1), slice(bx0, bx1))
    painted = 0
    for k, i in enumerate(keep):
        p = plates[i]
        t = depth[k]
        front = np.minimum.reduce([near] + [depth[j] for j in range(len(keep)) if j != k])
        # the plate's depth on its outline's anti-aliased fringe: the nearest of its own hits round the pixel
        t_edge = cv2.erode(np.where(np.isfinite(t), t, np.inf).astype(np.float64), np.ones((3, 3), np.uint8))
        seen = np.minimum(t, t_edge) < front
        if not seen.any():
            continue
        a = np.where(seen, _coverage(uv[i] - (bx0, by0), shape), 0.0).astype(np.float32)
        if not a.any():
            continue
        n = p.normal
        c = p.points.mean(axis=0)
        if np.dot(origin - c, n) < 0:
            n = -n                                           # the side the camera sees
        cu, cv_ = (int(np.clip(np.rint(q), 0, s - 1)) for q, s in
                   zip(cam.project_fast(c[None])[0] + (x0, y0), vignette.shape[::-1]))
        light = float(lamp.light(c[None], n[None])[0]) * gain * float(vignette[cv_, cu])
        bgr = np.asarray(albedo[p.material], dtype=float) * light
        col = np.array([0.114 * bgr[0] + 0.587 * bgr[1] + 0.299 * bgr[2]]) if ch == 1 else bgr
        region = img[win].astype(np.float32)
        if ch == 1:
            region = region * (1.0 - a) + np.float32(col[0]) * a
        else:
            region = region * (1.0 - a[..., None]) + col.astype(np.float32)[None, None, :] * a[..., None]
        img[win] = np.clip(np.rint(region), 0, 255).astype(img.dtype)
        full = a >= 0.5
        mask[win][full] = 0
        painted += int(full.sum())
    return painted
