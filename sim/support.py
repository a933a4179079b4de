"""What holds a part up, and what happens when nothing does (docs/architecture.md §6).

A released part drops straight down until one of its cubes meets a surface:
the table, the top of the regrasp table, or the top face of a cube of another
part.  It is stable when its centre of mass lies over the convex hull of its
contact patches; otherwise it tips over the nearest edge of that hull by a
quarter turn and drops again.  Every tip is reported by the world as a
``topple`` event (never hidden): the L-shape falling over during a regrasp is
half of SOMASS's real failures (thesis §7.2).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np

from sim.part import Part, split_rotation
from somass.geometry import Transform

#: A cube counts as touching a support when their faces are within this (mm).  Parts
#: differ in size by up to twice the tolerance per level (±0.3 mm each), so a part
#: resting on a larger neighbour may hang a little above its other support; it rocks
#: onto it (a tilt of a few degrees the 2.5D model does not show) rather than falling.
CONTACT_TOL = 2.0
#: How far a released cube may already overlap a surface and still rest on it (mm).
PENETRATION_TOL = 8.0


@dataclass(frozen=True)
class Surface:
    """A static horizontal surface: the table (no outline: infinite) or the regrasp table top."""

    name: str
    top: float
    outline: np.ndarray | None = None  #: 4×2 corners, or None for the whole table


@dataclass(frozen=True)
class Contact:
    """One patch where a resting part touches what holds it up: the supporter, the area, its centre.

    Friction acts over these patches (:mod:`sim.contact`): a part resting on
    another is held by friction to that part, not to the table, and carries
    its share of the weight there in proportion to the patch's area.
    """

    supporter: str   #: a surface's name or a part's
    area: float      #: mm²
    x: float         #: centre of the patch (mm, world)
    y: float


@dataclass(frozen=True)
class Settled:
    """Where a dropped part comes to rest and whether it stays there."""

    z: float                      #: the part's new height (centre of cell (0, 0, 0))
    hull: np.ndarray              #: k×2 convex hull of its contact patches
    stable: bool
    com: np.ndarray               #: its centre of mass (x, y)
    supporters: tuple[str, ...]   #: names of what it rests on
    contacts: tuple[Contact, ...] = ()  #: the patches it rests on, cube by cube


def _overlap(a: np.ndarray, b: np.ndarray) -> tuple[float, np.ndarray] | None:
    area, poly = cv2.intersectConvexConvex(a.astype(np.float32), b.astype(np.float32))
    if area <= 1e-3 or poly is None:
        return None
    return float(area), poly.reshape(-1, 2).astype(float)


def _centroid(poly: np.ndarray) -> np.ndarray:
    """The centre of area of a convex polygon (its vertex mean is not, where a vertex repeats)."""
    m = cv2.moments(poly.astype(np.float32))
    if abs(m["m00"]) < 1e-9:
        return poly.mean(axis=0)
    return np.array([m["m10"] / m["m00"], m["m01"] / m["m00"]])


#: mm added to bounding circles before they rule an overlap out (far above float32 rounding, far below a cube)
CLEAR = 1.0
def reach(p: Part) -> float:
    """The radius round (p.x, p.y) that holds every cube's footprint of *p* (its cells' offsets, turned by any yaw)."""
    return _reach(p.cells if isinstance(p.cells, tuple) else tuple(p.cells), p.cube)


@functools.lru_cache(maxsize=4096)
def _reach(cells: tuple, cube: float) -> float:
    """reach() per shape: asked for every part at every settle, made once."""
    return max(math.hypot(i, j) for i, j, _ in cells) * cube + cube * math.sqrt(0.5)


def settle(part: Part, others: list[Part], surfaces: list[Surface]) -> Settled:
    """Drop *part* from its present height onto what lies below it.

    A part whose bounding circle (:func:`reach`) is more than :data:`CLEAR`
    from *part*'s cannot overlap it, so its cubes' footprints are neither
    made nor intersected: the candidates, and so the result, are the same.
    """
    centres = part.cube_centres()
    half = part.cube / 2.0
    bottoms = centres[:, 2] - half
    # Candidate supporters per cube: (top height, outline, name, area).
    cands: list[list[tuple[float, np.ndarray, str, float]]] = []
    r0 = reach(part) + CLEAR
    other_feet = [(o, o.cube_centres(), [o.footprint(i) for i in range(len(o.cells))]) for o in others
                  if math.hypot(o.x - part.x, o.y - part.y) <= r0 + reach(o)]
    for i in range(len(part.cells)):
        fp = part.footprint(i)
        lst: list[tuple[float, np.ndarray, str, float]] = []
        for s in surfaces:
            if s.top > bottoms[i] + PENETRATION_TOL:
                continue
            if s.outline is None:
                lst.append((s.top, fp, s.name, part.cube * part.cube))
            else:
                hit = _overlap(fp, s.outline)
                if hit is not None:
                    lst.append((s.top, hit[1], s.name, hit[0]))
        for o, oc, feet in other_feet:
            for j, ofp in enumerate(feet):
                top = oc[j, 2] + o.cube / 2.0
                if top > bottoms[i] + PENETRATION_TOL:
                    continue
                hit = _overlap(fp, ofp)
                if hit is not None:
                    lst.append((top, hit[1], o.name, hit[0]))
        cands.append(lst)
    drops = [bottoms[i] - max((t for t, _, _, _ in c), default=-math.inf) for i, c in enumerate(cands)]
    d = min(drops)
    if not math.isfinite(d):  # nothing below at all: rest on the floor at z = 0
        d = float(bottoms.min())
    patches, names, contacts = [], set(), []
    for i, c in enumerate(cands):
        new_bottom = bottoms[i] - d
        for t, patch, name, area in c:
            if abs(new_bottom - t) <= CONTACT_TOL:
                patches.append(patch)
                names.add(name)
                mid = _centroid(patch)
                contacts.append(Contact(name, area, float(mid[0]), float(mid[1])))
    com = part.centre_of_mass()[:2]
    if patches:
        pts = np.vstack(patches).astype(np.float32)
        hull = cv2.convexHull(pts).reshape(-1, 2).astype(float)
        inside = cv2.pointPolygonTest(hull.astype(np.float32), (float(com[0]), float(com[1])), True)
        stable = inside >= -1e-6
    else:
        hull, stable = np.zeros((0, 2)), False
    return Settled(z=part.z - d, hull=hull, stable=bool(stable), com=com, supporters=tuple(sorted(names)),
                   contacts=tuple(contacts))


def _nearest_on_hull(hull: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The point of the hull's boundary nearest *p*, and that edge's direction."""
    best = None
    n = len(hull)
    for k in range(n):
        a, b = hull[k], hull[(k + 1) % n]
        ab = b - a
        L2 = float(ab @ ab)
        t = 0.0 if L2 == 0 else max(0.0, min(1.0, float((p - a) @ ab) / L2))
        q = a + t * ab
        dist = float(np.linalg.norm(p - q))
        if best is None or dist < best[0]:
            best = (dist, q, ab)
    assert best is not None
    return best[1], best[2]


def _axis_rotation(axis: np.ndarray, deg: float) -> np.ndarray:
    k = axis / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    t = math.radians(deg)
    return np.eye(3) + math.sin(t) * K + (1 - math.cos(t)) * K @ K


def tip_over(part: Part, settled: Settled) -> tuple[float, float]:
    """Turn *part* a quarter turn over the hull edge nearest its centre of mass.

    Mutates the part's cells and pose (it is then above its new support and
    must be settled again).  Returns the (x, y) of the pivot, for the event.
    """
    com = settled.com
    if len(settled.hull) == 0:  # no support at all: it falls flat where it is
        pivot = com.copy()
        out = np.array([1.0, 0.0])
    else:
        pivot, _ = _nearest_on_hull(settled.hull, com)
        out = com - pivot
        if np.linalg.norm(out) < 1e-9:
            out = np.array([1.0, 0.0])
    out = out / np.linalg.norm(out)
    # The tipping axis is the part's horizontal axis nearest z × out, so the
    # part stays axis aligned.
    want = np.cross([0.0, 0.0, 1.0], [out[0], out[1], 0.0])
    c, s = math.cos(math.radians(part.yaw)), math.sin(math.radians(part.yaw))
    axes = [np.array([c, s, 0.0]), np.array([-s, c, 0.0])]
    axis = max((a * (1 if a @ want >= 0 else -1) for a in axes), key=lambda a: float(a @ want))
    r = _axis_rotation(axis, 90.0)
    bottom = part.bottom
    pv = np.array([pivot[0], pivot[1], bottom])
    full = Transform.rz(part.yaw).matrix[:3, :3]
    new_rot = r @ full
    origin = np.array([part.x, part.y, part.z])
    new_origin = r @ (origin - pv) + pv
    q, yaw, _ = split_rotation(new_rot)
    part.reorient(q)
    part.x, part.y, part.z, part.yaw = float(new_origin[0]), float(new_origin[1]), float(new_origin[2]), yaw
    # Lift it so it drops onto whatever is there (never starts inside the table).
    lift = max(0.0, bottom - part.bottom) + 1.0
    part.z += lift
    return float(pivot[0]), float(pivot[1])
