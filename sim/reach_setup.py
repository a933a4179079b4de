"""The set-up of the reach accuracy test (thesis §4.7, figure 4-14), on the simulated cell.

The thesis placed the camera "540 to 600 mm" from the part, "330 mm above
the part", pitched "25 to 35 degrees" and yawed "-10 to 20 degrees", and
disturbed the parts "± 30 mm from their nominal positions" (§4.7).  This file
draws one trial's camera placement inside those ranges, builds the cell with
the RTX's camera there (through the ``[camera]`` table the rig reads), and
scores a trial by reading the truth.  It is sim-side: ``somass`` never sees
the placement; the experiment (``somass.experiments.reach_accuracy``) gets
only a cell of devices to run ``reach`` on and a scoring callback.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from sim import seeds
from sim.camera import sight
from sim.cell import SimCell, build
from sim.cellfile import CellSpec, load
from somass.geometry import Transform

#: The test's ranges (§4.7).
DISTANCE = (540.0, 600.0)   # mm, camera to part
PITCH = (25.0, 35.0)        # degrees down
YAW = (-10.0, 20.0)         # degrees off head-on
XY = 30.0                   # ± mm of part displacement

#: Where the hand meets the camera, relative to the part's nominal grasp point
#: (in the part's nominal frame): to one side and above, so that the camera
#: really follows the hand to the part (``head-follow-hand-to``).
MEETING_OFFSET = (0.0, 80.0, 110.0)


@dataclass(frozen=True)
class Placement:
    """What one trial drew (the truth; printed in the experiment's table, never given to modules)."""

    part: str
    distance: float
    pitch: float
    yaw: float
    eye: tuple[float, float, float]


def with_camera(spec: CellSpec, camera: dict[str, Any]) -> CellSpec:
    """*spec* with its ``[camera]`` table's fields replaced by *camera* (the cell's override hook), checked again."""
    table = dict(spec.raw.get("camera", {}))
    table.update(camera)
    return spec.with_tables(camera=table)


def trial(cell: str | Path | CellSpec, seed: int, part: str, max_rotation: float = 15.0,
          max_xy: float = XY, alone: bool = True, pitch: tuple[float, float] = PITCH,
          camera: dict[str, Any] | None = None, raw: dict[str, Any] | None = None) -> tuple[SimCell, Placement]:
    """Build the cell for one accuracy trial on *part*, with the camera drawn from §4.7's ranges.

    The camera's eye is placed *distance* mm from the part's nominal grasp
    point along a line of sight of the drawn pitch and yaw; the RTX starts
    aimed at the meeting place (``locations["meeting"]``, added to the
    devices), where the hand will be when ``reach`` begins.  With *alone*
    (the default) the part under test is the only one on the table, as in a
    test of one acquisition: the view is not cluttered by the parts lined up
    behind it (§4.8: "the part should be near the hand and not overlap with
    other parts").  *pitch* overrides the pitch range, *camera* adds fields
    to the ``[camera]`` table (a wide lens: ``{"focal": [150, 150]}``) and
    *raw* replaces other tables (``{"lamp": {...}}``): the failure tests of §4.7.
    """
    spec = cell if isinstance(cell, CellSpec) else load(cell)
    if part not in spec.parts:
        raise ValueError(f"the cell has no part {part!r} (it has {', '.join(sorted(spec.parts))})")
    rng = seeds.stream(seed, "reach-trial")
    d = float(rng.uniform(*DISTANCE))
    pitch = float(rng.uniform(*pitch))
    yaw = float(rng.uniform(*YAW))
    gx, gy, gz, gyaw = spec.parts[part].get
    nominal = Transform.xyz_rz(gx, gy, gz, gyaw)
    heading = gyaw + yaw                     # head-on to the fingers is along the hand's x
    eye = np.asarray(nominal.position) - d * sight(heading, pitch)
    meeting = nominal @ Transform.trans(*MEETING_OFFSET)
    aim_at = np.asarray(meeting.position) + np.array([0.0, 0.0, 40.0])   # between the fingertips and the marker
    v = aim_at - eye
    dist = float(np.linalg.norm(v))
    head = math.degrees(math.atan2(v[1], v[0]))
    pit = math.degrees(math.atan2(-v[2], math.hypot(v[0], v[1])))
    if alone:
        spec = spec.with_parts([part])
    spec2 = with_camera(spec, {"distance": [dist, dist], "pitch": [pit, pit], "yaw": [0.0, 0.0],
                               "heading": head, "target": [float(x) for x in aim_at], **(camera or {})})
    if raw:
        spec2 = spec2.with_tables(**raw)
    sc = build(spec2, seed, disturbance=(max_xy, max_rotation))
    locs = dict(sc.devices.locations)
    locs["meeting"] = meeting
    sc.devices = replace(sc.devices, locations=locs)
    sc.locations = locs
    return sc, Placement(part, d, pitch, yaw, tuple(float(x) for x in eye))


def truth(sc: SimCell, part: str) -> tuple[float, float, float]:
    """Where the part's grasped cube really is: (x, y, yaw) of the cube above its origin cube (scoring only)."""
    p = sc.world.parts[part]
    return float(p.x), float(p.y), float(p.yaw)
