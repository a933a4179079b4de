"""The truth of the simulated cell: parts, tables, the hand, and time (DESIGN §6).

The world holds where everything really is.  Behavioural modules never see it;
they drive devices (``sim.adept``, the camera engineer's ``sim.rig``) that act
on it, and scoring (``sim.score``) reads it at the end.

Contact is pymunk on the table plane, as DESIGN §6 prescribes:

* a part is one dynamic body with one box per cube (a concave polygon would
  silently become its hull);
* friction with the table is a pivot joint and a gear joint to the static
  body with ``max_bias = 0`` and ``max_force = μ·m·g`` (not ``space.damping``);
* shape filters per z-level: a cube collides only with what shares its level,
  so stacked parts slide over each other unless their cubes meet;
* the pushers (the two fingers, the sweeping edge) are kinematic bodies driven
  by velocity, so pymunk sees them move and the contacts are real;
* a fixed step (``Physics.step``), so nothing moves more than a fraction of a
  cube per step.  While nothing can touch anything the step is taken
  ``Physics.coarse`` at a time, which is where most of the speed comes from.

Heights are 2.5D (``sim.support``): a part lies in one of its 24 orientations,
rests on what is below it, and topples — with an event — when its centre of
mass is not over its support.

Time: :meth:`World.advance` runs the physics and every registered actor (the
Adept, the gripper, the camera head …); ``actor.step(dt)`` is called once per
physics step with that step's length.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import cv2
import numpy as np
import pymunk

from sim.config import EdgeGeometry, HandGeometry, Physics, RegraspTable
from sim.part import Part, split_rotation
from sim.solid import Solid
from sim.support import Surface, settle, tip_over
from somass.geometry import Transform

MAX_LEVELS = 31
#: A part faster than this (mm/s) is still moving.
REST_SPEED = 0.05
#: Penetration of both fingers together (mm) at which the closing jaw squeezes a part and stalls.
SQUEEZE = 0.5
#: A pusher closer than this (mm) to a part's bounding circle is stepped with the physics.
CONTACT_MARGIN = 3.0


class Actor(Protocol):
    def step(self, dt: float) -> None: ...


@dataclass(frozen=True)
class Event:
    """Something the world did that a run must not hide (a topple, a grasp, a release)."""

    time: float
    kind: str
    part: str
    where: tuple[float, float, float]
    detail: str = ""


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


def _box(w: float, h: float, cx: float = 0.0, cy: float = 0.0) -> list[tuple[float, float]]:
    return [(cx - w / 2, cy - h / 2), (cx + w / 2, cy - h / 2), (cx + w / 2, cy + h / 2), (cx - w / 2, cy + h / 2)]


def _overlaps(a: np.ndarray, b: np.ndarray) -> bool:
    import cv2

    area, _ = cv2.intersectConvexConvex(a.astype(np.float32), b.astype(np.float32))
    return area > 1e-3


def levels_mask(lo: float, hi: float, level: float) -> int:
    """The contact levels a body spanning heights [lo, hi] touches (2 mm overlap needed)."""
    first = max(0, math.floor((lo + 2.0) / level - 1.0) + 1)
    last = min(MAX_LEVELS - 1, math.ceil((hi - 2.0) / level) - 1)
    if last < first:
        return 0
    return ((1 << (last + 1)) - 1) ^ ((1 << first) - 1)


@dataclass
class World:
    """Everything that really is, and the clock it moves by."""

    parts: dict[str, Part]
    physics: Physics = field(default_factory=Physics)
    hand_geometry: HandGeometry = field(default_factory=HandGeometry)
    edge_geometry: EdgeGeometry = field(default_factory=EdgeGeometry)
    regrasp: RegraspTable | None = field(default_factory=RegraspTable)

    def __post_init__(self) -> None:
        ph = self.physics
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.space.iterations = ph.iterations
        self.events: list[Event] = []
        self.actors: list[Actor] = []
        self._t = 0.0      # physics time reached
        self._req = 0.0    # time asked for
        self._bodies: dict[str, pymunk.Body] = {}
        self._pcache: dict[str, tuple[float, int]] = {}   # per part in the space: reach (mm), level mask
        self._fcache: dict = {}
        self._awake: set[str] = set()   # parts that may move this step
        self._moved: set[str] = set()   # parts pushed since the world last came to rest
        self._close: list[str] = []
        self.speed_hint = 0.0           # mm/s the hand may move at (the arm sets it)
        self._was_moving = False
        # The hand's true pose and jaw.
        self.hand_pose: Transform = Transform.xyz_rz(0.0, 300.0, 300.0, 0.0)
        self.jaw_width: float = self.hand_geometry.open_width
        self.jaw_target: float = self.hand_geometry.open_width
        self.jaw_stalled: bool = False
        self.edge_down: bool = False
        self.held: str | None = None
        self._grasp: Transform | None = None
        self.surfaces = [Surface("table", 0.0)]
        if self.regrasp is not None:
            r = self.regrasp
            hx, hy = r.size[0] / 2, r.size[1] / 2
            outline = np.array([[r.x - hx, r.y - hy], [r.x + hx, r.y - hy], [r.x + hx, r.y + hy], [r.x - hx, r.y + hy]])
            self.surfaces.append(Surface("regrasp", r.height, outline))
        hg = self.hand_geometry
        self._fingers = [self._make_pusher(_box(hg.finger_width, hg.finger_thickness), ph.mu_finger) for _ in range(2)]
        eg = self.edge_geometry
        self._edge = self._make_pusher(_box(eg.thickness, eg.length), ph.mu_part) if eg.fitted else None
        for p in self.parts.values():
            p.density = ph.density
        for name in sorted(self.parts, key=lambda n: self.parts[n].bottom):
            self._drop(self.parts[name], cause="placed")
        self._update_pushers(0.0)

    # --- construction -----------------------------------------------------
    def _make_pusher(self, verts, mu: float) -> _Pusher:
        body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        shape = pymunk.Poly(body, verts)
        shape.friction = mu
        shape.filter = pymunk.ShapeFilter(categories=0, mask=0)
        self.space.add(body, shape)
        xs = [v[0] for v in verts]
        ys = [v[1] for v in verts]
        return _Pusher(body, shape, (max(xs) - min(xs), max(ys) - min(ys)))

    def _add_body(self, p: Part) -> None:
        ph = self.physics
        body = pymunk.Body()
        body.position = (p.x, p.y)
        body.angle = math.radians(p.yaw)
        shapes = []
        m_cube = p.mass / len(p.cells)
        for (i, j, k) in p.cells:
            sh = pymunk.Poly(body, _box(p.cube, p.cube, p.cube * i, p.cube * j))
            sh.mass = m_cube
            sh.friction = ph.mu_part
            lvl = min(MAX_LEVELS - 1, max(0, int(math.floor((p.z + p.cube * k) / ph.level))))
            sh.filter = pymunk.ShapeFilter(categories=1 << lvl, mask=1 << lvl)
            shapes.append(sh)
        self.space.add(body, *shapes)
        levels = 0
        for sh in shapes:
            levels |= sh.filter.categories
        reach = max(math.hypot(i, j) for i, j, _ in p.cells) * p.cube + p.cube * 0.75
        self._pcache[p.name] = (reach, levels)
        m = p.mass
        # Friction with what it rests on: a pivot joint per bottom cube, at that cube's
        # centre, each carrying its share of μ·m·g (max_bias = 0: it only resists
        # sliding, never pulls back).  Spread over the footprint like this, friction
        # turns a part pushed off its centre while it slides (Mason's limit surface),
        # which squares a part up against the sweeping edge (figure 4-6).  The gear
        # joint adds a small torque limit (μ·m·g times ``spin_lever``) that stops spinning.
        kmin = min(k for _, _, k in p.cells)
        feet = [(i, j) for i, j, k in p.cells if k == kmin]
        joints = []
        for (i, j) in feet:
            pivot = pymunk.PivotJoint(self.space.static_body, body, (0, 0), (p.cube * i, p.cube * j))
            pivot.max_bias = 0.0
            pivot.max_force = ph.mu_table * m * ph.gravity / len(feet)
            joints.append(pivot)
        gear = pymunk.GearJoint(self.space.static_body, body, 0.0, 1.0)
        gear.max_bias = 0.0
        gear.max_force = ph.mu_table * m * ph.gravity * ph.spin_lever
        joints.append(gear)
        self.space.add(*joints)
        self._bodies[p.name] = body
        self._awake.add(p.name)

    def _remove_body(self, name: str) -> None:
        body = self._bodies.pop(name, None)
        self._pcache.pop(name, None)
        if body is not None:
            self.space.remove(*body.constraints, *body.shapes, body)

    # --- time ---------------------------------------------------------------
    @property
    def now(self) -> float:
        """Simulated seconds since the cell was built."""
        return self._req

    def add_actor(self, actor: Actor) -> None:
        """Register *actor*: ``actor.step(dt)`` runs every physics step, before the contacts."""
        self.actors.append(actor)

    def advance(self, dt: float) -> None:
        """Let *dt* seconds of the world happen (fixed steps; coarse ones while nothing can touch)."""
        if dt < 0:
            raise ValueError("time does not run backwards")
        self._req += dt
        h = self.physics.step
        while self._t + 0.5 * h <= self._req:
            n = 1
            left = int(round((self._req - self._t) / h))
            if left > 1 and not self._awake and not self._contact_possible(self.physics.coarse * h):
                n = min(self.physics.coarse, left)
            self._step(n * h)

    def _step(self, dt: float) -> None:
        for a in self.actors:
            a.step(dt)
        self._jaw_step(dt)
        touching = self._update_pushers(dt)
        if self._awake or touching:
            self.space.step(dt)
            self._sync_parts()
            self._check_pinch()
            moving = self._parts_moving()
            if self._was_moving and not moving:
                self._after_motion()
            self._was_moving = moving
        self._t += dt

    # --- pushers --------------------------------------------------------------
    def _finger_boxes(self) -> list[Solid]:
        """The two fingers (upper part and white tip) in the world, as solids."""
        hg = self.hand_geometry
        out = []
        for side in (-1, 1):
            y = side * (self.jaw_width / 2 + hg.finger_thickness / 2)
            up_len = hg.finger_length - hg.tip_length
            upper = self.hand_pose @ Transform.trans(0, y, hg.tip_length / 2 + up_len / 2)
            tip = self.hand_pose @ Transform.trans(0, y, 0)
            out.append(Solid(upper, (hg.finger_width, hg.finger_thickness, up_len), "finger", "finger"))
            out.append(Solid(tip, (hg.finger_width, hg.finger_thickness, hg.tip_length), "fingertip", "finger"))
        return out

    def _finger_geometry(self) -> list[tuple[float, float, float, float, float, float]]:
        """Per finger: world centre (x, y), height range (lo, hi), footprint (w across, t along the jaw).

        The footprint is the finger's extent in the hand's yaw frame, so a
        pitched wrist (side grasp) lays the finger's length on the table plane.
        """
        hg = self.hand_geometry
        m = self.hand_pose.matrix
        pitch = math.atan2(-m[2, 0], m[2, 2])
        key = (round(pitch, 9), self.jaw_width)
        cached = self._fcache.get(key)
        if cached is None:
            cp, sp = math.cos(pitch), math.sin(pitch)
            rot = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
            cached = []
            for side in (-1.0, 1.0):
                y0 = side * (self.jaw_width / 2 + hg.finger_thickness / 2)
                xs = (-hg.finger_width / 2, hg.finger_width / 2)
                ys = (y0 - hg.finger_thickness / 2, y0 + hg.finger_thickness / 2)
                zs = (-hg.tip_length / 2, hg.finger_length - hg.tip_length / 2)
                local = np.array([[x, y, z] for x in xs for y in ys for z in zs])
                pts = local @ rot.T
                lo_, hi_ = pts.min(axis=0), pts.max(axis=0)
                cached.append(((lo_[0] + hi_[0]) / 2, (lo_[1] + hi_[1]) / 2, lo_[2], hi_[2],
                               hi_[0] - lo_[0], hi_[1] - lo_[1]))
            if len(self._fcache) > 64:
                self._fcache.clear()
            self._fcache[key] = cached
        cy, sy = m[0, 0] / max(1e-12, math.hypot(m[0, 0], m[1, 0])), m[1, 0] / max(1e-12, math.hypot(m[0, 0], m[1, 0]))
        if abs(m[2, 0]) > 0.999:  # pitched to ±90: yaw from the hand's y axis
            cy, sy = m[1, 1], -m[0, 1]
        tx, ty, tz = m[0, 3], m[1, 3], m[2, 3]
        return [(tx + cy * u - sy * v, ty + sy * u + cy * v, tz + lo, tz + hi, w, t) for (u, v, lo, hi, w, t) in cached]

    def _pusher_targets(self) -> list[tuple[_Pusher, float, float, float, float, float, bool]]:
        """Where the hand puts each pusher now: (pusher, x, y, angle, lo, hi, in use)."""
        ph = self.physics
        yaw = math.radians(self.hand_pose.yaw)
        out = []
        for pusher, (x, y, lo, hi, w, t) in zip(self._fingers, self._finger_geometry()):
            if abs(w - pusher.dims[0]) > 1e-6 or abs(t - pusher.dims[1]) > 1e-6:
                old = pusher.shape.filter
                self.space.remove(pusher.shape)
                pusher.shape = pymunk.Poly(pusher.body, _box(w, t))
                pusher.shape.friction = ph.mu_finger
                pusher.shape.filter = old
                pusher.dims = (w, t)
                self.space.add(pusher.shape)
            out.append((pusher, x, y, yaw, lo, hi, True))
        if self._edge is not None:
            eg = self.edge_geometry
            x, y, z = self.hand_pose.position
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

    def _drive(self, p: _Pusher, x: float, y: float, ang: float, lo: float, hi: float, on: bool, dt: float) -> bool:
        mask = levels_mask(lo, hi, self.physics.level) if on else 0
        p.lo, p.hi = lo, hi
        if p.shape.filter.mask != mask:
            p.shape.filter = pymunk.ShapeFilter(categories=mask, mask=mask)
        b = p.body
        pos = b.position
        da = (ang - b.angle + math.pi) % (2 * math.pi) - math.pi
        if dt > 0:
            p.speed = (math.hypot(x - pos.x, y - pos.y) + abs(da) * max(p.dims) / 2) / dt
        p.gap = self._gap(x, y, ang, p.dims, mask) if mask else math.inf
        p.close = tuple(self._close) if mask else ()
        p.active = dt > 0 and p.gap < CONTACT_MARGIN + p.speed * dt
        if p.active:
            self._awake.update(p.close)
            self._moved.update(p.close)
            b.velocity = ((x - pos.x) / dt, (y - pos.y) / dt)
            b.angular_velocity = da / dt
        else:
            b.position = (x, y)
            b.angle = ang
            b.velocity = (0.0, 0.0)
            b.angular_velocity = 0.0
        return p.active

    def _gap(self, x: float, y: float, ang: float, dims: tuple[float, float], mask: int) -> float:
        """Distance (mm) from a pusher's rectangle to the nearest part sharing its level (bounding circles)."""
        c, s = math.cos(ang), math.sin(ang)
        hw, ht = dims[0] / 2, dims[1] / 2
        best = math.inf
        close = []
        parts = self.parts
        hypot = math.hypot
        for name, (radius, levels) in self._pcache.items():
            if not levels & mask:
                continue
            p = parts[name]
            dx, dy = p.x - x, p.y - y
            ex = abs(c * dx + s * dy) - hw
            ey = abs(-s * dx + c * dy) - ht
            g = hypot(ex if ex > 0.0 else 0.0, ey if ey > 0.0 else 0.0) - radius
            if g < CONTACT_MARGIN + 20.0:
                close.append(name)
            if g < best:
                best = g
        self._close = close
        return best

    def _contact_possible(self, horizon: float) -> bool:
        """Could a pusher reach a part within *horizon* seconds, at the speed it may move?"""
        v = self.speed_hint + (2.0 * self.hand_geometry.finger_speed if self.jaw_moving else 0.0)
        for pusher, x, y, ang, lo, hi, on in self._pusher_targets():
            mask = levels_mask(lo, hi, self.physics.level) if on else 0
            if mask and self._gap(x, y, ang, pusher.dims, mask) < CONTACT_MARGIN + 20.0 + max(v, pusher.speed) * horizon:
                return True
        return False

    # --- the jaw --------------------------------------------------------------
    def set_jaw(self, target: float) -> None:
        """Start the fingers towards opening *target* (mm).  Opening lets go of a held part."""
        target = max(0.0, min(self.hand_geometry.open_width, float(target)))
        if target > self.jaw_width + 1e-9:
            self.jaw_stalled = False
            if self.held is not None:
                self.release()
        elif target < self.jaw_width - 1e-9 and self.held is None:
            self.jaw_stalled = False
        self.jaw_target = target

    @property
    def jaw_moving(self) -> bool:
        return not self.jaw_stalled and abs(self.jaw_width - self.jaw_target) > 1e-9

    def _jaw_step(self, dt: float) -> None:
        if self.jaw_stalled:
            return
        d = self.jaw_target - self.jaw_width
        stepd = 2.0 * self.hand_geometry.finger_speed * dt
        self.jaw_width = self.jaw_target if abs(d) <= stepd else self.jaw_width + math.copysign(stepd, d)

    def _check_pinch(self) -> None:
        if self.jaw_stalled or self.held is not None or self.jaw_target >= self.jaw_width:
            return
        # The pneumatic jaw stalls when it squeezes: both fingers pressing on the same
        # part and, between them, pressing into it (pymunk lets one finger sink in
        # while the other holds the part, so the depths are added).
        depth: list[dict[pymunk.Body, float]] = []
        for f in self._fingers:
            d: dict[pymunk.Body, float] = {}

            def seen(arb: pymunk.Arbiter, d: dict = d, me: pymunk.Body = f.body) -> None:
                pts = arb.contact_point_set.points
                if pts:
                    other = arb.shapes[1].body if arb.shapes[0].body is me else arb.shapes[0].body
                    d[other] = max(d.get(other, 0.0), -min(pt.distance for pt in pts))

            f.body.each_arbiter(seen)
            depth.append(d)
        both = {b for b in depth[0] if b in depth[1] and depth[0][b] > 0.02 and depth[1][b] > 0.02
                and depth[0][b] + depth[1][b] > SQUEEZE}
        for name, body in sorted(self._bodies.items()):
            if body in both:
                self._square_up(name)
                self.jaw_stalled = True
                self.grasp(name)
                return

    def _square_up(self, name: str) -> None:
        """A squeezed cube sits square and in the middle of the jaws (the snap, §4.1.3).

        Both fingers press on it, so it turns until a face lies flat on each
        finger and it is centred between them; the jaw then reads its width.
        The step-sized overshoot of the kinematic fingers is taken back.
        """
        p = self.parts[name]
        hx, hy, hz = self.hand_pose.position
        hyaw = self.hand_pose.yaw
        mask = self._fingers[0].shape.filter.mask
        centres = p.cube_centres()
        best = None
        for idx, (i, j, k) in enumerate(p.cells):
            lvl = int(math.floor((p.z + p.cube * k) / self.physics.level))
            if not (mask >> lvl) & 1:
                continue
            d = math.hypot(centres[idx, 0] - hx, centres[idx, 1] - hy)
            if best is None or d < best[0]:
                best = (d, idx)
        if best is None:
            return
        idx = best[1]
        rel = (p.yaw - hyaw + 45.0) % 90.0 - 45.0
        # Turn about the pinched cube's centre to square it with the fingers.
        cx, cy = centres[idx, 0], centres[idx, 1]
        c, s = math.cos(math.radians(-rel)), math.sin(math.radians(-rel))
        ox, oy = p.x - cx, p.y - cy
        p.x, p.y = cx + c * ox - s * oy, cy + s * ox + c * oy
        p.yaw -= rel
        # Centre it along the jaw axis (the hand's y).
        ja = math.radians(hyaw)
        jy = np.array([-math.sin(ja), math.cos(ja)])
        off = float((np.array([cx, cy]) - np.array([hx, hy])) @ jy)
        p.x -= off * jy[0]
        p.y -= off * jy[1]
        self.jaw_width = p.cube

    # --- grasping and releasing -----------------------------------------------
    def grasp(self, name: str) -> None:
        """The jaw has closed on *name*: from now on it rides with the hand."""
        p = self.parts[name]
        self._remove_body(name)
        self.held = name
        self._grasp = self.hand_pose.inverse() @ p.pose
        self.events.append(Event(self.now, "grasp", name, tuple(p.pose.position)))
        self._resettle_all(cause="support removed")

    def held_pose(self) -> Transform | None:
        if self.held is None or self._grasp is None:
            return None
        return self.hand_pose @ self._grasp

    def release(self) -> None:
        """Let go: the part takes the orientation the wrist gave it and drops onto its support."""
        if self.held is None:
            return
        name, pose = self.held, self.held_pose()
        assert pose is not None
        self.held, self._grasp = None, None
        p = self.parts[name]
        q, yaw, tilt = split_rotation(pose.matrix)
        p.reorient(q)
        p.x, p.y, p.z = pose.position
        p.yaw = yaw
        self.events.append(Event(self.now, "release", name, tuple(pose.position),
                                 f"tilt {tilt:.1f} deg" if tilt > 1.0 else ""))
        self._drop(p, cause="released")

    def _drop(self, p: Part, cause: str) -> None:
        self._remove_body(p.name)
        for _ in range(4):
            others = [o for n, o in self.parts.items() if n != p.name and n != self.held]
            s = settle(p, others, self.surfaces)
            p.z = s.z
            if s.stable:
                break
            px, py = tip_over(p, s)
            self.events.append(Event(self.now, "topple", p.name, (px, py, p.bottom),
                                     f"{cause}: centre of mass off its support on {', '.join(s.supporters) or 'nothing'}"))
        else:
            others = [o for n, o in self.parts.items() if n != p.name and n != self.held]
            p.z = settle(p, others, self.surfaces).z
        self._add_body(p)

    def _resettle_all(self, cause: str) -> None:
        for name in sorted(self._bodies, key=lambda n: self.parts[n].bottom):
            p = self.parts[name]
            others = [o for n, o in self.parts.items() if n != name and n != self.held]
            s = settle(p, others, self.surfaces)
            if abs(s.z - p.z) > 0.5 or not s.stable:
                self._drop(p, cause=cause)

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
                if math.hypot(p1.x - q.x, p1.y - q.y) < r1 + r2 + 5.0:
                    near.add(other)
        for name in sorted(near, key=lambda n: self.parts[n].bottom):
            if name not in self._bodies:
                continue
            p = self.parts[name]
            others = [o for n, o in self.parts.items() if n != name and n != self.held]
            st = settle(p, others, self.surfaces)
            if abs(st.z - p.z) > 0.5 or not st.stable:
                self._drop(p, cause="pushed")

    # --- vertical contact: what stops a descending hand -------------------------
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
        tips = [b for b in self._finger_boxes() if b.material == "fingertip"]
        for tip in tips:
            corners = tip.corners()
            lo = float(corners[:, 2].min())
            best = min(best, lo)  # the table
            fp = corners[:, :2]
            # the 8 corners project onto 4 distinct points; a polygon with repeated vertices is degenerate
            # for cv2.intersectConvexConvex (it then finds no overlap), so take their convex hull
            hull = cv2.convexHull(fp.astype(np.float32)).reshape(-1, 2)
            for o in others:
                cs = o.cube_centres()
                for i in range(len(o.cells)):
                    top = cs[i, 2] + o.cube / 2.0
                    if top > lo + 8.0 or lo - top > best:
                        continue
                    if _overlaps(hull, o.footprint(i)):
                        best = min(best, lo - top)
            for srf in self.surfaces[1:]:
                if srf.outline is not None and srf.top <= lo + 8.0 and _overlaps(hull, srf.outline):
                    best = min(best, lo - srf.top)
        return best

    # --- mirror physics into the parts ----------------------------------------
    def _sync_parts(self) -> None:
        for name in self._awake:
            body = self._bodies.get(name)
            if body is None:
                continue
            p = self.parts[name]
            pos = body.position
            p.x, p.y = float(pos.x), float(pos.y)
            p.yaw = (math.degrees(body.angle) + 180.0) % 360.0 - 180.0

    def _parts_moving(self) -> bool:
        """Which awake parts still move; a part at rest is stopped dead and falls asleep.

        A moving part wakes the parts whose bounding circles it is near, so a
        push passes on through touching parts.
        """
        moving = []
        for name in list(self._awake):
            body = self._bodies.get(name)
            if body is None:
                self._awake.discard(name)
                continue
            v = body.velocity
            if math.hypot(v.x, v.y) > REST_SPEED or abs(body.angular_velocity) > 1e-3:
                moving.append(name)
            else:
                body.velocity = (0.0, 0.0)
                body.angular_velocity = 0.0
                self._awake.discard(name)
        self._moved.update(moving)
        for name in moving:
            self._awake.add(name)
            r1 = self._pcache[name][0]
            p1 = self._bodies[name].position
            for other, (r2, _) in self._pcache.items():
                if other not in self._awake:
                    p2 = self._bodies[other].position
                    if math.hypot(p1.x - p2.x, p1.y - p2.y) < r1 + r2 + CONTACT_MARGIN:
                        self._awake.add(other)
        # Anything a pusher is pressing on stays awake while it presses.
        for pusher in list(self._fingers) + ([self._edge] if self._edge is not None else []):
            if pusher.active:
                self._awake.update(pusher.close)
        return bool(moving)

    def at_rest(self, name: str) -> bool:
        body = self._bodies.get(name)
        if body is None:
            return False
        v = body.velocity
        return math.hypot(v.x, v.y) <= REST_SPEED and abs(body.angular_velocity) <= 1e-3

    # --- views ------------------------------------------------------------------
    def part_pose(self, name: str) -> Transform:
        """Ground truth, for scoring and tests only — never for modules."""
        if name == self.held:
            pose = self.held_pose()
            assert pose is not None
            return pose
        return self.parts[name].pose

    def solids(self) -> list[Solid]:
        """Everything a camera could see, as oriented boxes (the renderer's contract)."""
        out: list[Solid] = []
        for name in sorted(self.parts):
            p = self.parts[name]
            s = p.cube
            base = self.part_pose(name)
            for (i, j, k) in p.cells:
                out.append(Solid(base @ Transform.trans(s * i, s * j, s * k), (s, s, s), "wood", name))
        hg = self.hand_geometry
        top = hg.finger_length - hg.tip_length / 2
        out.append(Solid(self.hand_pose @ Transform.trans(0, 0, top + hg.palm[2] / 2), hg.palm, "hand", "hand"))
        out.append(Solid(self.hand_pose @ Transform.trans(0, 0, top + hg.palm[2] + hg.marker[2] / 2),
                         hg.marker, "marker", "hand"))
        out.extend(self._finger_boxes())
        if self._edge is not None:
            eg = self.edge_geometry
            e = self._edge
            x, y, _ = self.hand_pose.position
            pose = Transform.xyz_rz(x, y, (e.lo + e.hi) / 2, self.hand_pose.yaw)
            out.append(Solid(pose, (eg.thickness, eg.length, eg.height), "edge", "edge"))
        if self.regrasp is not None:
            r = self.regrasp
            out.append(Solid(Transform.xyz_rz(r.x, r.y, r.height / 2), (r.size[0], r.size[1], r.height),
                             "regrasp", "regrasp"))
        return out
