"""The parts as pymunk bodies, and their friction with the table (docs/architecture.md, "The simulated cell").

Contact is pymunk on the table plane:

* a part is one dynamic body with one box per cube (a concave polygon would
  silently become its hull);
* friction with the table is a pivot joint and a gear joint to the static
  body with ``max_bias = 0`` and ``max_force = μ·m·g`` (not ``space.damping``);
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
    _awake: set[str]
    _moved: set[str]

    def _init_bodies(self) -> None:
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.space.iterations = self.physics.iterations
        self._bodies = {}
        self._pcache = {}      # per part in the space: reach (mm), level mask
        self._awake = set()    # parts that may move this step
        self._moved = set()    # parts pushed since the world last came to rest

    def _add_body(self, p: Part) -> None:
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
        self.space.add(*self._table_friction(p, body))
        self._bodies[p.name] = body
        self._awake.add(p.name)

    def _table_friction(self, p: Part, body: pymunk.Body) -> list[pymunk.Constraint]:
        """Friction with what *p* rests on, as joints to the static body.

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
        joints: list[pymunk.Constraint] = []
        for (i, j) in feet:
            pivot = pymunk.PivotJoint(self.space.static_body, body, (0, 0), (p.cube * i, p.cube * j))
            pivot.max_bias = 0.0
            pivot.max_force = ph.mu_table * m * ph.gravity / len(feet)
            joints.append(pivot)
        gear = pymunk.GearJoint(self.space.static_body, body, 0.0, 1.0)
        gear.max_bias = 0.0
        gear.max_force = ph.mu_table * m * ph.gravity * ph.spin_lever
        joints.append(gear)
        return joints

    def _remove_body(self, name: str) -> None:
        body = self._bodies.pop(name, None)
        self._pcache.pop(name, None)
        if body is not None:
            self.space.remove(*body.constraints, *body.shapes, body)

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
