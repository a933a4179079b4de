"""The kinematic pushers: the two fingers and the sweeping edge (docs/architecture.md, "The simulated cell").

The pushers are kinematic pymunk bodies driven by velocity, so pymunk sees
them move and the contacts are real.  A pusher is driven only while it is
within reach of a part sharing its contact level; elsewhere it is simply put
where the hand has it, and while no pusher can reach any part the world takes
its steps ``Physics.coarse`` at a time (:meth:`Pushers._contact_possible`),
which is where most of the simulation's speed comes from.

This is a mixin of :class:`sim.world.World`: the state it keeps is declared
below and made by :meth:`Pushers._init_pushers`; the hand's pose and jaw it
reads are the world's (and :mod:`sim.jaw`'s).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from sim.config import EdgeGeometry, HandGeometry, Physics
from sim.contact import CONTACT_MARGIN, box, levels_mask
from sim.owned import compose
from sim.part import Part
from sim.solid import Solid
from somass.geometry import Transform

#: How far beyond ``CONTACT_MARGIN`` (mm) a part still counts as near a pusher: it is kept awake while pressed.
NEAR_MARGIN = 20.0
#: Finger footprints remembered per (wrist pitch, jaw width) before the cache is emptied.
FOOTPRINT_CACHE = 64
#: Pusher height ranges whose contact levels are remembered before that cache is emptied.
LEVELS_CACHE = 1024

# pymunk's body setters, called directly: ``body.position = v`` goes through pymunk's typing
# mixin's ``__setattr__`` first (two Python frames that do nothing else), every physics step.
_SET_POSITION = vars(pymunk.Body)["position"].fset
_SET_ANGLE = vars(pymunk.Body)["angle"].fset
_SET_VELOCITY = vars(pymunk.Body)["velocity"].fset
_SET_SPIN = vars(pymunk.Body)["angular_velocity"].fset


@dataclass
class _Pusher:
    body: pymunk.Body
    shape: pymunk.Poly
    dims: tuple[float, float] = (0.0, 0.0)
    lo: float = 0.0
    hi: float = 0.0
    active: bool = False
    speed: float = 0.0        #: mm/s it moved at in the last step
    gap: float = math.inf     #: mm to the nearest part sharing its level
    close: tuple = ()         #: the parts within reach of it at the last step
    mask: int = 0             #: the contact levels its shape's filter is set to (kept here: pymunk's getter is slow)
    placed: tuple | None = None  #: (x, y, angle) it was put at and still is (None while velocity-driven)


def _finger_extents(hg: HandGeometry, pitch: float, jaw_width: float) -> list[tuple[float, ...]]:
    """Per finger, in the hand's yaw frame: centre (u, v), height range (lo, hi), footprint (w, t).

    The extents of the finger's box once the wrist is pitched by *pitch*
    (radians), so a side grasp lays the finger's length on the table plane.
    """
    cp, sp = math.cos(pitch), math.sin(pitch)
    rot = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    out = []
    for side in (-1.0, 1.0):
        y0 = side * (jaw_width / 2 + hg.finger_thickness / 2)
        xs = (-hg.finger_width / 2, hg.finger_width / 2)
        ys = (y0 - hg.finger_thickness / 2, y0 + hg.finger_thickness / 2)
        zs = (-hg.tip_length / 2, hg.finger_length - hg.tip_length / 2)
        local = np.array([[x, y, z] for x in xs for y in ys for z in zs])
        pts = local @ rot.T
        lo_, hi_ = pts.min(axis=0), pts.max(axis=0)
        # as Python floats (the same doubles): every physics step does arithmetic on them
        out.append(tuple(float(v) for v in ((lo_[0] + hi_[0]) / 2, (lo_[1] + hi_[1]) / 2, lo_[2], hi_[2],
                                            hi_[0] - lo_[0], hi_[1] - lo_[1])))
    return out


class Pushers:
    """Where the hand puts the fingers and the edge, and whether they may touch a part."""

    parts: dict[str, Part]
    physics: Physics
    hand_geometry: HandGeometry
    edge_geometry: EdgeGeometry
    space: pymunk.Space
    hand_pose: Transform
    jaw_width: float
    edge_down: bool
    speed_hint: float
    _pcache: dict[str, tuple[float, int]]
    _pcache_version: int
    _awake: set[str]
    _moved: set[str]
    _fingers: list[_Pusher]
    _edge: _Pusher | None
    _fcache: dict
    _lcache: dict
    _close: list[str]
    _targets: tuple | None
    jaw_moving: bool   # a property of the jaw (sim.jaw)

    def _init_pushers(self) -> None:
        ph = self.physics
        self._fcache = {}
        self._lcache: dict[tuple[float, float, float], int] = {}
        self._close = []
        self._targets = None            # (hand pose, jaw width, edge down, targets) last computed
        self._gap_kept: tuple | None = None  # see _gap_rows
        self._fboxes: tuple | None = None    # see _finger_boxes
        self._foffsets: tuple | None = None  # (hand geometry, jaw width, the fingers' offsets in the hand)
        self.speed_hint = 0.0           # mm/s the hand may move at (the arm sets it)
        self.edge_down = False
        hg = self.hand_geometry
        self._fingers = [self._make_pusher(box(hg.finger_width, hg.finger_thickness), ph.mu_finger) for _ in range(2)]
        eg = self.edge_geometry
        self._edge = self._make_pusher(box(eg.thickness, eg.length), ph.mu_part) if eg.fitted else None

    def _make_pusher(self, verts, mu: float) -> _Pusher:
        body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        shape = pymunk.Poly(body, verts)
        shape.friction = mu
        shape.filter = pymunk.ShapeFilter(categories=0, mask=0)
        self.space.add(body, shape)
        xs = [v[0] for v in verts]
        ys = [v[1] for v in verts]
        return _Pusher(body, shape, (max(xs) - min(xs), max(ys) - min(ys)))

    def _finger_boxes(self) -> list[Solid]:
        """The two fingers (upper part and white tip) in the world, as solids.

        Remembered for the hand's pose (the object), the jaw's width and the
        hand's geometry: a camera's frame and the descent's clearance ask for
        them at the same pose (solids are immutable, so the same ones serve).
        """
        kept = self._fboxes
        if kept is not None and kept[0] is self.hand_pose and kept[1] == self.jaw_width \
                and kept[2] is self.hand_geometry:
            return list(kept[3])
        hg = self.hand_geometry
        offs = self._foffsets
        if offs is None or offs[0] is not hg or offs[1] != self.jaw_width:
            offs = self._foffsets = (hg, self.jaw_width, [])
            for side in (-1, 1):
                y = side * (self.jaw_width / 2 + hg.finger_thickness / 2)
                up_len = hg.finger_length - hg.tip_length
                offs[2].append((Transform.trans(0, y, hg.tip_length / 2 + up_len / 2), Transform.trans(0, y, 0)))
        out = []
        up_len = hg.finger_length - hg.tip_length
        for up_off, tip_off in offs[2]:
            upper = compose(self.hand_pose, up_off)
            tip = compose(self.hand_pose, tip_off)
            out.append(Solid(upper, (hg.finger_width, hg.finger_thickness, up_len), "finger", "finger"))
            out.append(Solid(tip, (hg.finger_width, hg.finger_thickness, hg.tip_length), "fingertip", "finger"))
        self._fboxes = (self.hand_pose, self.jaw_width, hg, tuple(out))
        return out

    def _finger_geometry(self, m: list | None = None) -> list[tuple[float, float, float, float, float, float]]:
        """Per finger: world centre (x, y), height range (lo, hi), footprint (w across, t along the jaw).

        The footprint is the finger's extent in the hand's yaw frame, so a
        pitched wrist (side grasp) lays the finger's length on the table plane.
        *m* is the hand pose's matrix as nested lists, if the caller has it already.
        """
        # the matrix's entries as Python floats: the same doubles, without numpy's cost per scalar
        (m00, m01, _, tx), (m10, m11, _, ty), (m20, _, m22, tz), _ = m if m is not None else self.hand_pose.matrix.tolist()
        pitch = math.atan2(-m20, m22)
        key = (round(pitch, 9), self.jaw_width)
        cached = self._fcache.get(key)
        if cached is None:
            cached = _finger_extents(self.hand_geometry, pitch, self.jaw_width)
            if len(self._fcache) > FOOTPRINT_CACHE:
                self._fcache.clear()
            self._fcache[key] = cached
        cy, sy = m00 / max(1e-12, math.hypot(m00, m10)), m10 / max(1e-12, math.hypot(m00, m10))
        if abs(m20) > 0.999:  # pitched to ±90: yaw from the hand's y axis
            cy, sy = m11, -m01
        return [(tx + cy * u - sy * v, ty + sy * u + cy * v, tz + lo, tz + hi, w, t) for (u, v, lo, hi, w, t) in cached]

    def _pusher_targets(self) -> list[tuple[_Pusher, float, float, float, float, float, bool]]:
        """Where the hand puts each pusher now: (pusher, x, y, angle, lo, hi, in use).

        Remembered for the hand's pose (the object: the arm makes a new one
        whenever it moves the hand), the jaw's width and the edge: the world
        asks once whether contact is possible and once more to drive the
        pushers before the hand moves again.
        """
        key = (self.hand_pose, self.jaw_width, self.edge_down)
        last = self._targets
        if last is not None and last[0] is key[0] and last[1] == key[1] and last[2] == key[2]:
            return last[3]
        out = self._compute_targets()
        self._targets = (*key, out)        # holding the pose keeps its identity from being reused
        return out

    def _compute_targets(self) -> list[tuple[_Pusher, float, float, float, float, float, bool]]:
        ph = self.physics
        # the pose's matrix once, as Python floats; yaw and position as Transform.yaw and .position compute them
        m = self.hand_pose.matrix.tolist()
        yaw = math.radians(math.degrees(math.atan2(m[1][0], m[0][0])))
        out = []
        for pusher, (x, y, lo, hi, w, t) in zip(self._fingers, self._finger_geometry(m)):
            if abs(w - pusher.dims[0]) > 1e-6 or abs(t - pusher.dims[1]) > 1e-6:
                old = pusher.shape.filter
                self.space.remove(pusher.shape)
                pusher.shape = pymunk.Poly(pusher.body, box(w, t))
                pusher.shape.friction = ph.mu_finger
                pusher.shape.filter = old
                pusher.dims = (w, t)
                self.space.add(pusher.shape)
            out.append((pusher, x, y, yaw, lo, hi, True))
        if self._edge is not None:
            eg = self.edge_geometry
            x, y, z = m[0][3], m[1][3], m[2][3]
            lo = max(eg.clearance, z - eg.stroke + eg.clearance) if self.edge_down else z + eg.lifted
            out.append((self._edge, x, y, yaw, lo, lo + eg.height, self.edge_down))
        return out

    def _update_pushers(self, dt: float) -> bool:
        """Move the kinematic pushers to where the hand now is; True if one may touch a part this step.

        A pusher is driven by velocity (so pymunk sees it move) only while it
        is within reach of a part that shares its level; elsewhere it is
        simply put where the hand has it.
        """
        touching = False
        for pusher, x, y, ang, lo, hi, on in self._pusher_targets():
            touching |= self._drive(pusher, x, y, ang, lo, hi, on, dt)
        return touching

    def _levels(self, lo: float, hi: float) -> int:
        """``levels_mask(lo, hi, level)``, remembered: a hand moving level asks for the same heights step after step."""
        key = (lo, hi, self.physics.level)
        mask = self._lcache.get(key)
        if mask is None:
            if len(self._lcache) > LEVELS_CACHE:
                self._lcache.clear()
            mask = self._lcache[key] = levels_mask(lo, hi, self.physics.level)
        return mask

    def _drive(self, p: _Pusher, x: float, y: float, ang: float, lo: float, hi: float, on: bool, dt: float) -> bool:
        mask = self._levels(lo, hi) if on else 0
        p.lo, p.hi = lo, hi
        if p.mask != mask:
            p.shape.filter = pymunk.ShapeFilter(categories=mask, mask=mask)
            p.mask = mask
        b = p.body
        # A kinematic body put somewhere with no velocity stays exactly there (pymunk adds 0·dt), so
        # while it is only put, where it was put is where it is, and putting it there again is nothing:
        # the pymunk calls are skipped, not the state changed.
        if p.placed is not None:
            px, py, pa = p.placed
        else:
            pos = b.position
            px, py, pa = pos.x, pos.y, b.angle
        da = (ang - pa + math.pi) % (2 * math.pi) - math.pi
        if dt > 0:
            p.speed = (math.hypot(x - px, y - py) + abs(da) * max(p.dims) / 2) / dt
        p.gap = self._gap(x, y, ang, p.dims, mask) if mask else math.inf
        p.close = tuple(self._close) if mask else ()
        p.active = dt > 0 and p.gap < CONTACT_MARGIN + p.speed * dt
        if p.active:
            self._awake.update(p.close)
            self._moved.update(p.close)
            _SET_VELOCITY(b, ((x - px) / dt, (y - py) / dt))
            _SET_SPIN(b, da / dt)
            p.placed = None
        else:
            if p.placed is None or (px, py) != (x, y):
                _SET_POSITION(b, (x, y))
            if p.placed is None or pa != ang:
                _SET_ANGLE(b, ang)
            if p.placed is None:
                _SET_VELOCITY(b, (0.0, 0.0))
                _SET_SPIN(b, 0.0)
            p.placed = (x, y, ang)
        return p.active

    def _gap(self, x: float, y: float, ang: float, dims: tuple[float, float], mask: int) -> float:
        """Distance (mm) from a pusher's rectangle to the nearest part sharing its level (bounding circles)."""
        c, s = math.cos(ang), math.sin(ang)
        hw, ht = dims[0] / 2, dims[1] / 2
        best = math.inf
        close = []
        hypot = math.hypot
        near = CONTACT_MARGIN + NEAR_MARGIN
        for name, p, radius, levels in self._gap_rows():
            if not levels & mask:
                continue
            dx, dy = p.x - x, p.y - y
            ex = abs(c * dx + s * dy) - hw
            ey = abs(-s * dx + c * dy) - ht
            g = hypot(ex if ex > 0.0 else 0.0, ey if ey > 0.0 else 0.0) - radius
            if g < near:
                close.append(name)
            if g < best:
                best = g
        self._close = close
        return best

    def _gap_rows(self) -> list[tuple[str, Part, float, int]]:
        """``(name, part, radius, levels)`` of every part in the space, in ``_pcache``'s order.

        Remembered until :mod:`sim.contact` adds or removes a body (it counts
        them in ``_pcache_version``), so the per-step gap test does no
        dictionary look-ups.
        """
        kept = self._gap_kept
        if kept is not None and kept[0] == self._pcache_version:
            return kept[1]
        parts = self.parts
        rows = [(name, parts[name], radius, levels) for name, (radius, levels) in self._pcache.items()]
        self._gap_kept = (self._pcache_version, rows)
        return rows

    def _contact_possible(self, horizon: float) -> bool:
        """Could a pusher reach a part within *horizon* seconds, at the speed it may move?"""
        v = self.speed_hint + (2.0 * self.hand_geometry.finger_speed if self.jaw_moving else 0.0)
        for pusher, x, y, ang, lo, hi, on in self._pusher_targets():
            mask = self._levels(lo, hi) if on else 0
            reach = CONTACT_MARGIN + NEAR_MARGIN + max(v, pusher.speed) * horizon
            if mask and self._gap(x, y, ang, pusher.dims, mask) < reach:
                return True
        return False

    def _wake_pressed(self) -> None:
        """Anything a pusher is pressing on stays awake while it presses."""
        for pusher in list(self._fingers) + ([self._edge] if self._edge is not None else []):
            if pusher.active:
                self._awake.update(pusher.close)
