"""Settling and toppling in the world: what a part or a descending hand comes to rest on (docs/architecture.md).

Heights are 2.5D (:mod:`sim.support`): a part lies in one of its 24
orientations, rests on what is below it, and topples — with an event — when
its centre of mass is not over its support.  The world re-settles parts when
it places or releases one, when a grasp takes away another's support, and when
pushed parts come to rest; and it answers how far the hand can still descend
before a fingertip or the held part meets something (side contacts are
pymunk's, :mod:`sim.contact`).

This is a mixin of :class:`sim.world.World`: the state it keeps is declared
below and made by :meth:`Settling._init_surfaces`.
"""
from __future__ import annotations

import math

import cv2
import numpy as np
import pymunk

from sim.config import RegraspTable
from sim.event import Event
from sim.part import Part, split_rotation
from sim.solid import Solid
from sim.support import CLEAR, Surface, reach, settle, tip_over

#: Times a dropped part may tip over before it is left where it lands.
MAX_TOPPLES = 4
#: A part whose resting height differs from its own by more than this (mm) is dropped again.
RESETTLE = 0.5
#: Parts whose bounding circles come this close (mm) to a pushed part are re-settled with it.
NEAR_PUSHED = 5.0
#: A cube top or table top more than this (mm) above a fingertip's bottom cannot stop it descending.
TIP_REACH = 8.0


def _footprint(p: Part, centre: np.ndarray) -> np.ndarray:
    """``p.footprint(i)`` for the cube whose centre ``p.cube_centres()[i]`` is *centre*, in the same operations.

    The descent asks for it cube after cube, every few physics steps; taking
    the centres the caller already has saves computing all of them again per cube.
    """
    cx, cy, _ = centre
    h = p.cube / 2.0
    c, s = math.cos(math.radians(p.yaw)), math.sin(math.radians(p.yaw))
    corners = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
    r = np.array([[c, -s], [s, c]])
    return corners @ r.T + np.array([cx, cy])


_reach = reach
#: mm added to a bounding circle before it rules an overlap out (far above float32 rounding, far below a cube)
_CLEAR = CLEAR


def _overlaps(a: np.ndarray, b: np.ndarray) -> bool:
    area, _ = cv2.intersectConvexConvex(a.astype(np.float32), b.astype(np.float32))
    return area > 1e-3


class Settling:
    """Dropping parts onto their supports, re-settling after a change, and the hand's vertical clearance."""

    parts: dict[str, Part]
    regrasp: RegraspTable | None
    events: list[Event]
    held: str | None
    surfaces: list[Surface]
    _bodies: dict[str, pymunk.Body]
    _pcache: dict[str, tuple[float, int]]
    _moved: set[str]
    _support: dict  # per part, the sim.support.Contact patches it rests on (sim.contact)

    def _init_surfaces(self) -> None:
        self.surfaces = [Surface("table", 0.0)]
        if self.regrasp is not None:
            r = self.regrasp
            hx, hy = r.size[0] / 2, r.size[1] / 2
            outline = np.array([[r.x - hx, r.y - hy], [r.x + hx, r.y - hy], [r.x + hx, r.y + hy], [r.x - hx, r.y + hy]])
            self.surfaces.append(Surface("regrasp", r.height, outline))

    def _others(self, name: str) -> list[Part]:
        """The parts *name* may rest on: all but itself and the one in the hand."""
        return [o for n, o in self.parts.items() if n != name and n != self.held]

    def _drop(self, p: Part, cause: str) -> None:
        """Drop *p* onto what is below it (toppling it while it is not stable) and hold it there by friction."""
        self._remove_body(p.name)
        for _ in range(MAX_TOPPLES):
            s = settle(p, self._others(p.name), self.surfaces)
            p.z = s.z
            if s.stable:
                break
            px, py = tip_over(p, s)
            on = ", ".join(s.supporters) or "nothing"
            self.events.append(Event(self.now, "topple", p.name, (px, py, p.bottom),
                                     f"{cause}: centre of mass off its support on {on}"))
        else:
            s = settle(p, self._others(p.name), self.surfaces)
            p.z = s.z
        self._add_body(p, s.contacts)
        self._refresh_friction()

    def _resettle(self, names, cause: str) -> None:
        """Drop again, lowest first, each of *names* no longer resting where it is.

        A part still resting where it is, on parts, takes up the patches it
        rests on now (it may have slid from one support onto another), and its
        friction joints are made again there.
        """
        for name in sorted(names, key=lambda n: self.parts[n].bottom):
            if name not in self._bodies:
                continue
            p = self.parts[name]
            st = settle(p, self._others(name), self.surfaces)
            if abs(st.z - p.z) > RESETTLE or not st.stable:
                self._drop(p, cause=cause)
            elif self._on_parts(name) or any(c.supporter in self._bodies for c in st.contacts):
                self._detach_friction(name)
                self._support[name] = st.contacts
                self._attach_friction(name)
        self._refresh_friction()

    def _resettle_all(self, cause: str) -> None:
        self._resettle(list(self._bodies), cause)

    def _after_motion(self) -> None:
        """Parts have just come to rest: anything pushed off its support falls now.

        Only the parts that moved, and those standing near them, are looked at.
        """
        moved = set(self._moved)
        self._moved.clear()
        if not moved:
            return
        near = set(moved)
        for name in moved:
            if name not in self._pcache:
                continue
            r1, p1 = self._pcache[name][0], self.parts[name]
            for other, (r2, _) in self._pcache.items():
                q = self.parts[other]
                if math.hypot(p1.x - q.x, p1.y - q.y) < r1 + r2 + NEAR_PUSHED:
                    near.add(other)
        self._resettle(near, "pushed")

    def vertical_clearance(self) -> float:
        """How far the hand can still go straight down (mm) before something stops it.

        What stops it is the held part meeting its support, or a fingertip
        landing on the table or on the top of a cube.  Negative means it is
        already pressing in that far.  (Side contacts are pymunk's.)
        """
        best = math.inf
        others = [o for n, o in self.parts.items() if n != self.held]
        held = self.held_pose()
        if held is not None:
            p = self.parts[self.held]  # type: ignore[index]
            q, yaw, _ = split_rotation(held.matrix)
            ghost = Part(p.name, p.piece, p.cube, p.cells, *held.position, yaw=yaw)
            ghost.reorient(q)
            best = min(best, ghost.z - settle(ghost, others, self.surfaces).z)
        for tip in self._finger_boxes():
            if tip.material == "fingertip":
                best = self._tip_clearance(tip, others, best)
        return best

    def _tip_clearance(self, tip: Solid, others: list[Part], best: float) -> float:
        """*best*, or less if *tip* meets the table, a cube top or the regrasp table sooner."""
        corners = tip.corners()
        lo = float(corners[:, 2].min())
        best = min(best, lo)  # the table
        fp = corners[:, :2]
        # the 8 corners project onto 4 distinct points; a polygon with repeated vertices is degenerate
        # for cv2.intersectConvexConvex (it then finds no overlap), so take their convex hull
        hull = cv2.convexHull(fp.astype(np.float32)).reshape(-1, 2)
        # a part whose bounding circle is clear of the tip's cannot overlap it: skipped before its cubes are
        # made (the result is the same: only overlapping cubes lower *best*)
        tx, ty = float(fp[:, 0].mean()), float(fp[:, 1].mean())
        tr = float(np.hypot(fp[:, 0] - tx, fp[:, 1] - ty).max()) + _CLEAR
        for o in others:
            if math.hypot(o.x - tx, o.y - ty) > tr + _reach(o):
                continue
            cs = o.cube_centres()
            for i in range(len(o.cells)):
                top = cs[i, 2] + o.cube / 2.0
                if top > lo + TIP_REACH or lo - top > best:
                    continue
                if _overlaps(hull, _footprint(o, cs[i])):
                    best = min(best, lo - top)
        for srf in self.surfaces[1:]:
            if srf.outline is not None and srf.top <= lo + TIP_REACH and _overlaps(hull, srf.outline):
                best = min(best, lo - srf.top)
        return best
