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

import numpy as np
import pymunk

from sim.config import EdgeGeometry, HandGeometry, Physics, RegraspTable
from sim.part import Part, split_rotation
from sim.solid import Solid
from sim.support import Surface, settle, tip_over
from somass.lang.values import Transform

MAX_LEVELS = 31
#: A part faster than this (mm/s) is still moving.
REST_SPEED = 0.05
#: Penetration (mm) at which the closing jaw is squeezing a part and stalls.
SQUEEZE = 0.3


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


def _box(w: float, h: float, cx: float = 0.0, cy: float = 0.0) -> list[tuple[float, float]]:
    return [(cx - w / 2, cy - h / 2), (cx + w / 2, cy - h / 2), (cx + w / 2, cy + h / 2), (cx - w / 2, cy + h / 2)]


def _overlaps(a: np.ndarray, b: np.ndarray) -> bool:
    import cv2

    area, _ = cv2.intersectConvexConvex(a.astype(np.float32), b.astype(np.float32))
    return area > 1e-3


def levels_mask(lo: float, hi: float, level: float) -> int:
    """The contact levels a body spanning heights [lo, hi] touches (2 mm overlap needed)."""
    m = 0
    for k in range(MAX_LEVELS):
        if lo < level * (k + 1) - 2.0 and hi > level * k + 2.0:
            m |= 1 << k
    return m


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
        self._active = True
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
        self._update_pushers(0.0, teleport=True)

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
            if not self._active and left > 1 and not self._contact_possible():
                n = min(self.physics.coarse, left)
            self._step(n * h)

    def _step(self, dt: float) -> None:
        for a in self.actors:
            a.step(dt)
        self._jaw_step(dt)
        touching = self._update_pushers(dt, teleport=False)
        if self._active or touching:
            self.space.step(dt)
            self._sync_parts()
            self._check_pinch()
            moving = self._parts_moving()
            if self._was_moving and not moving:
                self._after_motion()
            self._was_moving = moving
            self._active = moving or touching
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

    def _update_pushers(self, dt: float, teleport: bool) -> bool:
        """Move the kinematic pushers to where the hand now is; True if one may touch a part."""
        ph = self.physics
        yaw = math.radians(self.hand_pose.yaw)
        touching = False
        margin = 10.0 + 1000.0 * max(dt, ph.step * ph.coarse)
        for pusher, (x, y, lo, hi, w, t) in zip(self._fingers, self._finger_geometry()):
            if abs(w - pusher.dims[0]) > 1e-6 or abs(t - pusher.dims[1]) > 1e-6:
                old = pusher.shape.filter
                self.space.remove(pusher.shape)
                pusher.shape = pymunk.Poly(pusher.body, _box(w, t))
                pusher.shape.friction = ph.mu_finger
                pusher.shape.filter = old
                pusher.dims = (w, t)
                self.space.add(pusher.shape)
            self._drive(pusher, x, y, yaw, lo, hi, True, dt, teleport, margin + max(w, t))
            touching |= pusher.active
        if self._edge is not None:
            eg = self.edge_geometry
            x, y, z = self.hand_pose.position
            lo = max(eg.clearance, z - eg.stroke + eg.clearance) if self.edge_down else z + eg.lifted
            self._drive(self._edge, x, y, yaw, lo, lo + eg.height, self.edge_down, dt, teleport,
                        margin + eg.length / 2)
            touching |= self._edge.active
        return touching

    def _drive(self, p: _Pusher, x: float, y: float, ang: float, lo: float, hi: float, on: bool,
               dt: float, teleport: bool, margin: float) -> None:
        mask = levels_mask(lo, hi, self.physics.level) if on else 0
        p.lo, p.hi = lo, hi
        if p.shape.filter.mask != mask:
            p.shape.filter = pymunk.ShapeFilter(categories=mask, mask=mask)
        p.active = bool(mask) and self._near_parts(x, y, mask, margin)
        b = p.body
        if teleport or dt <= 0 or not p.active:
            b.position = (x, y)
            b.angle = ang
            b.velocity = (0.0, 0.0)
            b.angular_velocity = 0.0
        else:
            pos = b.position
            b.velocity = ((x - pos.x) / dt, (y - pos.y) / dt)
            da = (ang - b.angle + math.pi) % (2 * math.pi) - math.pi
            b.angular_velocity = da / dt

    def _near_parts(self, x: float, y: float, mask: int, margin: float) -> bool:
        for name, (radius, levels) in self._pcache.items():
            if not levels & mask:
                continue
            pos = self._bodies[name].position
            r = radius + margin
            if abs(pos.x - x) < r and abs(pos.y - y) < r:
                return True
        return False

    def _contact_possible(self) -> bool:
        """Is a pusher near a part that shares its level?  (Its margin covers a coarse step at 1 m/s.)"""
        pushers = list(self._fingers) + ([self._edge] if self._edge is not None else [])
        return any(p.active for p in pushers)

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
        self._active = True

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
        # The pneumatic jaw stalls when it squeezes: both fingers pressing into the same
        # part, not merely touching a corner of a cube that can still turn square.
        touched: list[set[pymunk.Body]] = []
        for f in self._fingers:
            s: set[pymunk.Body] = set()

            def seen(arb: pymunk.Arbiter, s: set[pymunk.Body] = s) -> None:
                pts = arb.contact_point_set.points
                if pts and min(pt.distance for pt in pts) < -SQUEEZE:
                    s.update(sh.body for sh in arb.shapes)

            f.body.each_arbiter(seen)
            touched.append(s)
        both = touched[0] & touched[1]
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
        self._active = True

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
        """Parts have just come to rest: anything pushed off its support falls now."""
        self._resettle_all(cause="pushed")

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
            hull = fp[np.argsort(np.arctan2(fp[:, 1] - fp[:, 1].mean(), fp[:, 0] - fp[:, 0].mean()))]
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
        for name, body in self._bodies.items():
            p = self.parts[name]
            p.x, p.y = float(body.position.x), float(body.position.y)
            p.yaw = (math.degrees(body.angle) + 180.0) % 360.0 - 180.0

    def _parts_moving(self) -> bool:
        moving = False
        for body in self._bodies.values():
            v = body.velocity
            if math.hypot(v.x, v.y) > REST_SPEED or abs(body.angular_velocity) > 1e-3:
                moving = True
            else:
                body.velocity = (0.0, 0.0)
                body.angular_velocity = 0.0
        return moving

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
