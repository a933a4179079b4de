"""The parts as pymunk bodies, and their friction with the table (docs/architecture.md, "The simulated cell").

Contact is pymunk on the table plane:

* a part is one dynamic body with one box per cube (a concave polygon would
  silently become its hull);
* friction with the table is a pivot joint and a gear joint to the static
  body with ``max_bias = 0`` and ``max_force = μ·m·g`` (not ``space.damping``);
* a part resting on other parts is held by friction to *them*, not to the
  table: one pivot joint per contact patch to the supporting body, carrying
  the patch's share (by area) of the weight at μ of wood on wood, and one gear
  joint per supporter.  Pushed from below, it rides along; pushed itself, it
  slides over its supports, and they feel the reaction.  The normal force a
  part's friction carries is its *load*: its own weight and the shares of
  everything resting on it (:meth:`Bodies._refresh_friction`);
* shape filters per z-level: a cube collides only with what shares its level,
  so stacked parts slide over each other unless their cubes meet.

Only parts that may move are stepped ("awake"); a part at rest is stopped dead
and sleeps until a pusher or a moving neighbour comes near.  This is a mixin of
:class:`sim.world.World`: the state it keeps is declared below and made by
:meth:`Bodies._init_bodies`.
"""
from __future__ import annotations

import math

import pymunk

from sim.config import Physics
from sim.part import Part
from sim.support import Contact

#: Contact levels there are: pymunk shape filters have 32 category bits, one kept spare.
MAX_LEVELS = 31
#: A part faster than this (mm/s) is still moving.
REST_SPEED = 0.05
#: A pusher closer than this (mm) to a part's bounding circle is stepped with the physics.
CONTACT_MARGIN = 3.0


def box(w: float, h: float, cx: float = 0.0, cy: float = 0.0) -> list[tuple[float, float]]:
    """The corners of a *w* × *h* rectangle centred on (*cx*, *cy*), anticlockwise."""
    return [(cx - w / 2, cy - h / 2), (cx + w / 2, cy - h / 2), (cx + w / 2, cy + h / 2), (cx - w / 2, cy + h / 2)]


def levels_mask(lo: float, hi: float, level: float) -> int:
    """The contact levels a body spanning heights [lo, hi] touches (2 mm overlap needed)."""
    first = max(0, math.floor((lo + 2.0) / level - 1.0) + 1)
    last = min(MAX_LEVELS - 1, math.ceil((hi - 2.0) / level) - 1)
    if last < first:
        return 0
    return ((1 << (last + 1)) - 1) ^ ((1 << first) - 1)


class Bodies:
    """The parts in the pymunk space: adding and removing them, mirroring them back, rest and wake-up."""

    parts: dict[str, Part]
    physics: Physics
    space: pymunk.Space
    _bodies: dict[str, pymunk.Body]
    _pcache: dict[str, tuple[float, int]]
    _pcache_version: int
    _awake: set[str]
    _moved: set[str]
    _support: dict[str, tuple[Contact, ...]]
    _friction: dict[str, list[tuple[pymunk.Constraint, str | None, float, float]]]
    surfaces: list  # sim.support.Surface, made by sim.settle

    def _init_bodies(self) -> None:
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.space.iterations = self.physics.iterations
        self._bodies = {}
        self._pcache = {}      # per part in the space: reach (mm), level mask
        self._pcache_version = 0   # counts the changes to _pcache (sim.pushers keeps rows made from it)
        self._awake = set()    # parts that may move this step
        self._moved = set()    # parts pushed since the world last came to rest
        self._support = {}     # per part in the space: the patches it rests on (sim.support.Contact)
        # per part in the space: its friction joints, each (joint, supporting part or None for a
        # surface, μ, share): max_force = μ · load · g · share (share carries spin_lever for a gear)
        self._friction = {}

    def _add_body(self, p: Part, contacts: tuple[Contact, ...] = ()) -> None:
        ph = self.physics
        body = pymunk.Body()
        body.position = (p.x, p.y)
        body.angle = math.radians(p.yaw)
        shapes = []
        m_cube = p.mass / len(p.cells)
        for (i, j, k) in p.cells:
            sh = pymunk.Poly(body, box(p.cube, p.cube, p.cube * i, p.cube * j))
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
        self._pcache_version += 1
        self._bodies[p.name] = body
        self._support[p.name] = tuple(contacts)
        self._attach_friction(p.name)
        self._awake.add(p.name)

    def _on_parts(self, name: str) -> bool:
        """Whether *name* rests (at least partly) on another part rather than only on surfaces."""
        return any(c.supporter in self._bodies for c in self._support.get(name, ()))

    def _attach_friction(self, name: str) -> None:
        """Make *name*'s friction joints to what it rests on now (its old ones must be gone)."""
        p, body = self.parts[name], self._bodies[name]
        if self._on_parts(name):
            joints = self._support_friction(p, body, self._support[name])
        else:
            joints = self._table_friction(p, body)
        self.space.add(*(j for j, _, _, _ in joints))
        self._friction[name] = joints

    def _detach_friction(self, name: str) -> None:
        """Take *name*'s friction joints out of the space (those still in it)."""
        body = self._bodies.get(name)
        for j, sup, _, _ in self._friction.pop(name, []):
            if sup is None or self._bodies.get(sup) is j.a:
                if body is not None and j.b is body:
                    self.space.remove(j)

    def _support_friction(self, p: Part, body: pymunk.Body, contacts: tuple[Contact, ...]):
        """Friction with the parts (and surfaces) *p* rests on: a pivot joint per contact patch.

        Each patch carries the share of *p*'s load its area is of the whole
        contact area, at μ of wood on wood where the supporter is a part and
        of wood on cloth where it is a surface; the pivot joins the two bodies
        at the patch's centre, so the friction resists their relative sliding
        there and the supporter feels the reaction.  A gear joint per supporter
        resists relative spinning with that supporter's share (``spin_lever``,
        as for the table).  A supporter not in the space yet (a world still
        being built) is taken as the table until :meth:`_refresh_friction`.
        """
        ph = self.physics
        total = sum(c.area for c in contacts)
        joints: list[tuple[pymunk.Constraint, str | None, float, float]] = []
        shares: dict[str | None, float] = {}
        mus: dict[str | None, float] = {}
        for c in contacts:
            sup = c.supporter if c.supporter in self._bodies else None
            other = self._bodies[sup] if sup is not None else self.space.static_body
            mu = ph.mu_part if sup is not None else ph.mu_table
            share = c.area / total
            a = other.world_to_local((c.x, c.y)) if sup is not None else (0.0, 0.0)
            pivot = pymunk.PivotJoint(other, body, a, body.world_to_local((c.x, c.y)))
            pivot.max_bias = 0.0
            joints.append((pivot, sup, mu, share))
            shares[sup] = shares.get(sup, 0.0) + share
            mus[sup] = mu
        for sup, share in shares.items():
            other = self._bodies[sup] if sup is not None else self.space.static_body
            gear = pymunk.GearJoint(other, body, 0.0, 1.0)
            gear.max_bias = 0.0
            joints.append((gear, sup, mus[sup], share * ph.spin_lever))
        m = p.mass
        for j, _, mu, share in joints:
            j.max_force = mu * m * ph.gravity * share
        return joints

    def _refresh_friction(self) -> None:
        """After the supports changed: every part held by what it rests on now, at its load.

        A part whose supporter was taken out of the space (grasped, dropped
        again) lost the joints to it with it; it gets new ones.  Then the
        loads: a part's friction carries its own weight and the shares of the
        parts resting on it (found top down), so a support under a pushed
        rider is held to the table by both weights.
        """
        for name in list(self._bodies):
            joints = self._friction.get(name)
            stale = joints is None or any(sup is not None and self._bodies.get(sup) is not j.a
                                          for j, sup, _, _ in joints)
            if not stale and self._on_parts(name) and any(sup is None for _, sup, _, _ in joints):
                stale = True   # it was attached to the table while its supporter was not yet in the space
            if stale:
                self._detach_friction(name)
                self._attach_friction(name)
        load = {n: self.parts[n].mass for n in self._bodies}
        for name in sorted(self._bodies, key=lambda n: -self.parts[n].bottom):
            contacts = [c for c in self._support.get(name, ()) if c.supporter in self._bodies]
            total = sum(c.area for c in self._support.get(name, ()))
            for c in contacts:
                load[c.supporter] += load[name] * c.area / total
        ph = self.physics
        for name, joints in self._friction.items():
            m = load[name]
            if len(joints) and joints[0][1] is None and not self._on_parts(name):
                n = len(joints) - 1
                for j, _, mu, share in joints[:-1]:
                    j.max_force = mu * m * ph.gravity / n
                joints[-1][0].max_force = mu * m * ph.gravity * ph.spin_lever
                continue
            for j, _, mu, share in joints:
                j.max_force = mu * m * ph.gravity * share

    def _table_friction(self, p: Part, body: pymunk.Body):
        """Friction with the table (or the regrasp table) *p* rests on, as joints to the static body.

        A pivot joint per bottom cube, at that cube's centre, each carrying its
        share of μ·m·g (max_bias = 0: it only resists sliding, never pulls
        back).  Spread over the footprint like this, friction turns a part
        pushed off its centre while it slides (Mason's limit surface), which
        squares a part up against the sweeping edge (figure 4-6).  The gear
        joint adds a small torque limit (μ·m·g times ``spin_lever``) that stops
        spinning.
        """
        ph = self.physics
        m = p.mass
        kmin = min(k for _, _, k in p.cells)
        feet = [(i, j) for i, j, k in p.cells if k == kmin]
        joints: list[tuple[pymunk.Constraint, str | None, float, float]] = []
        for (i, j) in feet:
            pivot = pymunk.PivotJoint(self.space.static_body, body, (0, 0), (p.cube * i, p.cube * j))
            pivot.max_bias = 0.0
            pivot.max_force = ph.mu_table * m * ph.gravity / len(feet)
            joints.append((pivot, None, ph.mu_table, 1.0 / len(feet)))
        gear = pymunk.GearJoint(self.space.static_body, body, 0.0, 1.0)
        gear.max_bias = 0.0
        gear.max_force = ph.mu_table * m * ph.gravity * ph.spin_lever
        joints.append((gear, None, ph.mu_table, ph.spin_lever))
        return joints

    def _remove_body(self, name: str) -> None:
        """Take *name* out of the space, with its friction joints and the joints of what rests on it."""
        body = self._bodies.get(name)
        if body is None:
            return
        # The joints still in the space that hold this body: its own (those to a supporter taken out
        # before it went with that supporter) and those of the parts resting on it.
        live = [j for j, sup, _, _ in self._friction.get(name, []) if sup is None or self._bodies.get(sup) is j.a]
        for rider, joints in self._friction.items():
            if rider != name:
                live.extend(j for j, sup, _, _ in joints if sup == name and j.a is body)
        del self._bodies[name]
        self._pcache.pop(name, None)
        self._pcache_version += 1
        self._support.pop(name, None)
        self._friction.pop(name, None)
        self.space.remove(*live, *body.shapes, body)

    def _sync_parts(self) -> None:
        """Mirror the awake bodies' poses into the parts (pymunk is the truth while they move)."""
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
            self._wake_near(name)
        return bool(moving)

    def _wake_near(self, name: str) -> None:
        """*name* moves: it stays awake, and so does every part whose bounding circle it nearly meets."""
        self._awake.add(name)
        r1 = self._pcache[name][0]
        p1 = self._bodies[name].position
        for other, (r2, _) in self._pcache.items():
            if other not in self._awake:
                p2 = self._bodies[other].position
                if math.hypot(p1.x - p2.x, p1.y - p2.y) < r1 + r2 + CONTACT_MARGIN:
                    self._awake.add(other)

    def at_rest(self, name: str) -> bool:
        body = self._bodies.get(name)
        if body is None:
            return False
        v = body.velocity
        return math.hypot(v.x, v.y) <= REST_SPEED and abs(body.angular_velocity) <= 1e-3
