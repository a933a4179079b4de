"""The truth of the simulated cell: parts, tables, the hand, and time (docs/architecture.md, "The simulated cell").

The world holds where everything really is.  Behavioural modules never see it;
they drive devices (``sim.adept``, the camera engineer's ``sim.rig``) that act
on it, and scoring (``sim.score``) reads it at the end.

:class:`World` is a façade over four concerns, each in a file of its own:

* :mod:`sim.contact` — the parts as pymunk bodies on the table plane, their
  friction with the table, which of them may move, and when they come to rest;
* :mod:`sim.pushers` — the fingers and the sweeping edge as kinematic bodies
  driven by velocity, so the contacts are real;
* :mod:`sim.jaw` — the pneumatic jaw, the squeeze that stalls it, grasping and
  releasing;
* :mod:`sim.settle` — the 2.5D heights: dropping a part onto its support,
  toppling it (with an event) when its centre of mass is not over it, and how
  far a descending hand can go.

They are mixins over one shared state rather than separate objects: one
physics step touches all of them (a pusher wakes parts, a squeeze grasps a
body and re-settles the rest), and keeping one object keeps the order of
every operation — and so every run of a seed — exactly as it was.  Each mixin
declares the state it reads and makes its own in an ``_init_*`` method, which
:meth:`World.__post_init__` calls in the order the pymunk space needs.

Time: :meth:`World.advance` runs the physics and every registered actor (the
Adept, the gripper, the camera head …); ``actor.step(dt)`` is called once per
physics step with that step's length.  The step is fixed (``Physics.step``),
so nothing moves more than a fraction of a cube per step; while nothing can
touch anything it is taken ``Physics.coarse`` at a time.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field
from typing import Callable, Protocol

from sim.config import EdgeGeometry, HandGeometry, Physics, RegraspTable
from sim.contact import Bodies, levels_mask
from sim.event import Event
from sim.jaw import Jaw
from sim.owned import compose
from sim.part import Part
from sim.pushers import Pushers
from sim.settle import Settling
from sim.solid import CubeSolids, Solid
from somass.geometry import Transform

__all__ = ["Actor", "Event", "World", "levels_mask"]   # Event and levels_mask: where callers have always found them


class Actor(Protocol):
    def step(self, dt: float) -> None: ...


@dataclass
class World(Pushers, Jaw, Settling, Bodies):
    """Everything that really is, and the clock it moves by."""

    parts: dict[str, Part]
    physics: Physics = field(default_factory=Physics)
    hand_geometry: HandGeometry = field(default_factory=HandGeometry)
    edge_geometry: EdgeGeometry = field(default_factory=EdgeGeometry)
    regrasp: RegraspTable | None = field(default_factory=RegraspTable)

    def __post_init__(self) -> None:
        self.events: list[Event] = []
        self._cube_solids = CubeSolids()
        self._hand_kept: tuple | None = None        # (hand pose, jaw and edge key, solids): see _hand_solids
        self._regrasp_solid: tuple | None = None
        self._palm_offsets: tuple | None = None     # (hand geometry, the palm's and the marker's offsets in the hand)
        self.actors: list[Actor] = []
        #: what else a camera sees, each a callable giving drawables (sim.triangles' cards, §5.3.1)
        self.fixtures: list[Callable[[], list]] = []
        self._t = 0.0      # physics time reached
        self._req = 0.0    # time asked for
        self._was_moving = False
        # The hand's true pose; the jaw, the pushers and the parts' bodies (in that
        # order: the pushers join the pymunk space before any part does).
        self.hand_pose: Transform = Transform.xyz_rz(0.0, 300.0, 300.0, 0.0)
        self._init_bodies()
        self._init_jaw()
        self._init_surfaces()
        self._init_pushers()
        for p in self.parts.values():
            p.density = self.physics.density
        for name in sorted(self.parts, key=lambda n: self.parts[n].bottom):
            self._drop(self.parts[name], cause="placed")
        self._update_pushers(0.0)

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
            self._wake_pressed()
            if self._was_moving and not moving:
                self._after_motion()
            self._was_moving = moving
        self._t += dt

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
            out.extend(self._cube_solids.of(p, self.part_pose(name) if name == self.held else None))
        out.extend(self._hand_solids())
        if self.regrasp is not None:
            r = self.regrasp
            kept = self._regrasp_solid
            if kept is None or kept[0] is not r:
                kept = self._regrasp_solid = (r, Solid(Transform.xyz_rz(r.x, r.y, r.height / 2),
                                                       (r.size[0], r.size[1], r.height), "regrasp", "regrasp"))
            out.append(kept[1])
        for f in self.fixtures:
            out.extend(f())
        return out

    def _hand_solids(self) -> list[Solid]:
        """The palm, the marker, the fingers and the edge where the hand is, remembered while it stays put.

        A camera grabs many frames while the hand is still (the head moving,
        a look before a move); the arm makes a new pose object whenever the
        hand moves, so the same object, jaw width and edge heights give the
        very solids made last time (immutable), and the same frame.
        """
        e = self._edge
        key = struct.pack("3d", self.jaw_width, e.lo, e.hi) if e is not None else struct.pack("d", self.jaw_width)
        kept = self._hand_kept
        if kept is not None and kept[0] is self.hand_pose and kept[1] == key and kept[3] is self.hand_geometry \
                and kept[4] is self.edge_geometry:
            return kept[2]
        hg = self.hand_geometry
        offs = self._palm_offsets
        if offs is None or offs[0] is not hg:
            top = hg.finger_length - hg.tip_length / 2
            offs = self._palm_offsets = (hg, Transform.trans(0, 0, top + hg.palm[2] / 2),
                                         Transform.trans(0, 0, top + hg.palm[2] + hg.marker[2] / 2))
        out = [Solid(compose(self.hand_pose, offs[1]), hg.palm, "hand", "hand"),
               Solid(compose(self.hand_pose, offs[2]), hg.marker, "marker", "hand")]
        out.extend(self._finger_boxes())
        if e is not None:
            eg = self.edge_geometry
            x, y, _ = self.hand_pose.position
            pose = Transform.xyz_rz(x, y, (e.lo + e.hi) / 2, self.hand_pose.yaw)
            out.append(Solid(pose, (eg.thickness, eg.length, eg.height), "edge", "edge"))
        self._hand_kept = (self.hand_pose, key, out, self.hand_geometry, self.edge_geometry)
        return out
