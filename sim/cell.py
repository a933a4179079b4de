"""Build a simulated cell from a cell file and a seed (docs/architecture.md §5, §6).

``build(path_or_spec, seed)`` is what ``somass run`` and the tests call: it
draws this run's truth from the seed — each part's dimensional error, its
displacement from the nominal get location (within ``[disturbance]``, or the
caller's override), the Adept's errors, and (through ``sim.rig``) the cameras
the cell declares and where they stand — and returns the world, the
devices a plan's modules may use, and the nominal locations and constants a
plan is written against.  Each concern draws from its own named stream
(``sim.seeds``), so the same seed always gives the same cell.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from sim import seeds
from sim.adept import AdeptArm, AdeptErrors, AdeptGripper, SweepEdge
from sim.block_line import lay
from sim.rtx_arm import RTXArm, RTXArmErrors
from sim.cellfile import CellSpec, load
from sim.clock import SimClock
from sim.part import Part
from sim.rig import Rig, attach
from sim.world import World
from somass.devices import Cell
from somass.geometry import Transform


@dataclass
class SimCell:
    """A built cell: the truth (``world``), what modules get (``devices``), and the nominal values."""

    spec: CellSpec
    seed: int
    world: World
    devices: Cell
    locations: dict[str, Transform]
    constants: dict[str, float]
    rig: Rig | None = None  #: the heads, cameras and the observer (``sim.rig``), or None without cameras

    @property
    def overview(self):
        return getattr(self.rig, "overview", None) if self.rig is not None else None


def make_parts(spec: CellSpec, seed: int, disturbance: tuple[float, float] | None = None) -> dict[str, Part]:
    """The parts as this seed has them: sizes within ``tolerance``, poses within the disturbance."""
    if spec.line is not None and disturbance is None:
        return lay(spec, seed)       # chapter 5's blocks: in a line anywhere in the working area
    xy, yaw = disturbance if disturbance is not None else spec.disturbance
    tol = seeds.stream(seed, "tolerance")
    dist = seeds.stream(seed, "disturbance")
    parts = {}
    for name in sorted(spec.parts):
        ps = spec.parts[name]
        s = spec.cube + float(tol.uniform(-spec.tolerance, spec.tolerance))
        dx, dy = (float(v) for v in dist.uniform(-xy, xy, size=2))
        dyaw = float(dist.uniform(-yaw, yaw))
        gx, gy, _, gyaw = ps.get
        nominal = Transform.xyz_rz(gx, gy, 0.0, gyaw)
        pos = nominal.apply((dx, dy, 0.0))
        parts[name] = Part(name, ps.piece, s, ps.cubes, x=float(pos[0]), y=float(pos[1]), z=s / 2.0,
                           yaw=gyaw + dyaw, density=spec.physics.density)
    return parts


def build(cell: str | Path | CellSpec, seed: int = 0,
          disturbance: tuple[float, float] | None = None, cameras: bool = True,
          lean: float | None = None) -> SimCell:
    """Build the cell *cell* (a path or a parsed spec) for *seed*.

    The devices are those the cell file's ``[devices]`` declare: the
    manipulator (its arm, gripper and edge), and, through ``sim.rig``, the
    camera heads and the cameras, carried or fixed.  *disturbance* overrides
    the cell file's ``[disturbance]`` ranges as ``(± mm, ± degrees)``.  With
    ``cameras=False`` no camera is attached (faster, for runs that need no vision).  When the RTX
    manipulates it is driven in its motor coordinates (:class:`sim.rtx_arm.RTXArm`); *lean* then fixes
    the lean of its column (degrees) instead of drawing it.
    """
    spec = cell if isinstance(cell, CellSpec) else load(cell)
    world = World(make_parts(spec, seed, disturbance), physics=spec.physics, hand_geometry=spec.hand,
                  edge_geometry=spec.edge, regrasp=spec.regrasp)
    a = spec.adept
    manipulator = spec.devices.manipulator
    rng = seeds.stream(seed, "adept" if manipulator == "adept" else f"arm/{manipulator}")
    if manipulator == "rtx":
        arm = RTXArm(world, rng, seeds.stream(seed, "arm/rtx-motion"), Transform.xyz_rz(*a.home),
                     RTXArmErrors.draw(rng, a.repeatability, a.accuracy, lean=lean), speed=a.speed)
    else:
        errors = AdeptErrors.draw(rng, a.repeatability, a.accuracy)
        arm = AdeptArm(world, rng, home=Transform.xyz_rz(*a.home), speed=a.speed, errors=errors)
    gripper = AdeptGripper(world, seeds.stream(seed, "gripper"))
    edge = SweepEdge(world) if spec.edge.fitted else None
    rig = attach(world, spec, seed) if cameras else None
    locations = spec.nominal.locations
    constants = spec.constants
    h = spec.nominal.hand
    devices = Cell(
        clock=SimClock(world), hand=arm, gripper=gripper, edge=edge,
        heads=dict(rig.heads) if rig else {}, cameras=dict(rig.cameras) if rig else {},
        carriers=dict(rig.carriers) if rig else {}, primary=rig.primary if rig else None,
        name=spec.name, locations=locations, constants=constants, hand_shape=h,
    )
    return SimCell(spec, seed, world, devices, locations, constants, rig)
