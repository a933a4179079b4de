"""Conkie's two white triangles (thesis §5.3.1, figure 5-2), and one trial of aligning them, with its truth.

"The targets for the stereo vision system to track were simple, two white
triangles.  One was fixed to the robot hand the tip pointing downward, the
other lay on the surface table in the working region with the tip pointing
upward" (§5.3.1).  Here both are white cards (:class:`sim.plate.Plate`):

* the **hand's**: in the plane of the fingers (the hand's y-z plane), centred
  under the tool point, its base :data:`HAND_DROP` below it and its tip
  :data:`HEIGHT` lower, held by a thin black stem from the palm; it moves with
  the hand (``World.hand_pose``), so at the hand's yaw 90 it faces the
  cameras (they look from +y), and the white fingertips above it stay apart
  from it in the images;
* the **table's**: standing upright on its base, facing the cameras, its tip
  :data:`HEIGHT` above the table, anywhere within ±:data:`AREA`/2 of the cell's
  ``target`` location (the thesis's "area 10×10 cm"), drawn per seed from
  ``sim.seeds.stream(seed, "triangles")``.

The cards are seen, not touched (no physics).  Neither the sizes nor where the
table's card is are told to somass: the modules find the tips in the images.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from sim import seeds
from sim.cell import SimCell, build
from sim.cellfile import CellSpec
from sim.plate import Plate
from sim.solid import Solid
from somass.geometry import Transform

BASE = 36.0        #: mm, each triangle's base
HEIGHT = 40.0      #: mm, from base to tip
HAND_DROP = 14.0   #: mm below the tool point of the hand triangle's base (the white tips reach 8 mm below it)
STEM = 4.0         #: mm, the black stem's side, from the palm down to the card
AREA = 100.0       #: mm, the side of the square the table's triangle is anywhere in (§5.3.1: 10 x 10 cm)


@dataclass(frozen=True)
class Triangles:
    """Where the table's triangle stands (truth) and the cards as the cameras see them."""

    x: float                 #: the table triangle's tip (mm, world)
    y: float
    yaw: float = 0.0         #: degrees; 0: the card in the x-z plane, facing the cameras

    def table_tip(self) -> np.ndarray:
        return np.array([self.x, self.y, HEIGHT])

    def table_plate(self) -> Plate:
        c, s = math.cos(math.radians(self.yaw)), math.sin(math.radians(self.yaw))
        h = BASE / 2.0
        pts = ((self.x - h * c, self.y - h * s, 0.0), (self.x + h * c, self.y + h * s, 0.0), (self.x, self.y, HEIGHT))
        return Plate(pts, "white", "table-triangle")

    @staticmethod
    def hand_tip(hand_pose: Transform) -> np.ndarray:
        """The hand triangle's tip in the world for the hand's true pose."""
        return np.asarray(hand_pose.apply((0.0, 0.0, -HAND_DROP - HEIGHT)), dtype=float)

    @staticmethod
    def hand_plate(hand_pose: Transform) -> Plate:
        h = BASE / 2.0
        local = ((0.0, -h, -HAND_DROP), (0.0, h, -HAND_DROP), (0.0, 0.0, -HAND_DROP - HEIGHT))
        pts = [hand_pose.apply(p) for p in local]
        return Plate(tuple((float(q[0]), float(q[1]), float(q[2])) for q in pts), "white", "hand-triangle")

    @staticmethod
    def stem(hand_pose: Transform, top: float) -> Solid:
        """The black stem from the palm's underside (*top* above the tool point) to the card's base."""
        length = top + HAND_DROP
        return Solid(hand_pose @ Transform.trans(0.0, 0.0, top - length / 2.0), (STEM, STEM, length), "hand", "hand")

    def fixture(self, world) -> Callable[[], list]:
        """What the world adds to what its cameras see (``World.fixtures``)."""
        table = self.table_plate()
        hg = world.hand_geometry
        top = hg.finger_length - hg.tip_length / 2.0

        def drawables() -> list:
            return [self.stem(world.hand_pose, top), self.hand_plate(world.hand_pose), table]
        return drawables


class TrianglesCellError(ValueError):
    """A cell the triangles cannot be set up on (its message names the file and what is missing)."""


def check(spec: CellSpec) -> None:
    """Refuse a cell without what the triangles need: a ``target`` location and the RTX with two fixed cameras."""
    where = f"{spec.path}: error:"
    if "target" not in spec.nominal.locations:
        raise TrianglesCellError(f"{where} locations.target is missing (the middle of the area the table's "
                                 "triangle stands in; see plans/cells/stereo-triangles.toml)")
    if spec.devices.manipulator != "rtx" or set(spec.devices.fixed) != {"left", "right"}:
        raise TrianglesCellError(f"{where} devices: the triangles need the RTX (manipulator = \"rtx\") and two "
                                 "fixed cameras named left and right")


def place(sc: SimCell) -> Triangles:
    """This seed's table triangle: anywhere in the AREA square round the cell's ``target`` location."""
    t = sc.locations["target"]
    x, y, _ = t.position
    rng = seeds.stream(sc.seed, "triangles")
    dx, dy = (float(v) for v in rng.uniform(-AREA / 2.0, AREA / 2.0, size=2))
    return Triangles(float(x) + dx, float(y) + dy)


def attach(sc: SimCell) -> Triangles:
    """Put this seed's two triangles into *sc*'s world (the cameras see them from now on)."""
    tri = place(sc)
    sc.world.fixtures.append(tri.fixture(sc.world))
    return tri


def build_triangles(cell, seed: int, lean: float | None = None) -> tuple[SimCell, Triangles]:
    """The triangles cell for *seed*, the two cards in it."""
    sc = build(cell, seed, lean=lean)
    return sc, attach(sc)


def trial(cell, seed: int, lean: float | None = None):
    """(the built cell, tip_error(), frames(), sim_time()) for one seed: the devices and the truth's callbacks.

    ``tip_error()`` is (distance, horizontal, vertical) in mm from the hand's
    tip to the table's, vertical positive when the hand's is above.
    """
    sc, tri = build_triangles(cell, seed, lean)
    cams = [sc.rig.cameras[c] for c in ("left", "right")] if sc.rig is not None else []

    def tip_error() -> tuple[float, float, float]:
        d = Triangles.hand_tip(sc.world.hand_pose) - tri.table_tip()
        return float(np.linalg.norm(d)), float(math.hypot(d[0], d[1])), float(d[2])
    return sc, tip_error, (lambda: sum(c.grabs for c in cams)), (lambda: float(sc.world.now))
