"""The simulator's reading of a cell file: the nominal cell plus what only the cell may know (docs/architecture.md §6; thesis §4.3).

The nominal part of a cell (constants, locations, parts, hand and edge size,
which devices it has) is read once by :mod:`somass.cellfile`, the loader the
software uses too.  This file adds only what the software must never see:
the ranges the truth is drawn from (``[disturbance]``, ``[tolerance]``), the
robots' error models (``[adept]``, ``[rtx]`` when the RTX manipulates), the
physics (``[physics]``), the rest of the hand's and the edge's build
(``[hand]``, ``[edge]``), and the optics (``sim.optics``).  Each of those
sections is a frozen dataclass filled by the one schema reader
(:class:`somass.cellfile.schema.Reader`), its ranges declared in
:data:`BOUNDS`; every mistake is a :class:`CellError` naming the file, the
line and the field::

    plans/cells/x.toml:46:1: error: field parts.b4.get: expected 4 numbers [x, y, z, yaw] (or 3, yaw 0; mm and degrees), got [260.0, 480.0]
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping

from sim.config import EdgeGeometry, HandGeometry, Physics, RegraspTable
from sim.optics import Optics
from sim.optics import parse as parse_optics
from somass.cellfile import (CellDocument, CellFileError, DeviceDecl, NominalCell, PartDesc, document_from_mapping,
                             nominal_cell, parse_document, read_document)
from somass.cellfile.load import EDGE_KEYS, HAND_KEYS, NOMINAL_KEYS
from somass.cellfile.schema import Bound, Reader

#: The one error type of cell files (the name sim callers have always caught).
CellError = CellFileError

PartSpec = PartDesc

#: A tolerance must leave every drawn cube a cube: at most this share of the nominal cube (the thesis's
#: hand-made parts are within ±0.3 mm of 30 mm, a hundredth).
TOLERANCE_SHARE = 0.1


@dataclass(frozen=True)
class AdeptSpec:
    repeatability: float = 0.025     #: mm (§4.3: the AdeptOne)
    accuracy: float = 0.3            #: mm, amplitude of the smooth accuracy field
    speed: float = 200.0             #: mm/s, the default speed
    home: tuple[float, float, float, float] = (0.0, 300.0, 300.0, 0.0)


#: The RTX as the manipulator (chapters 5 and 6): the same arm model with the RTX's error magnitudes (§5.6:
#: accuracy 2-4 mm, repeatability about 0.5 mm) and speed (the ``[camera.rtx]`` defaults).
RTX_ARM = AdeptSpec(repeatability=0.5, accuracy=3.0, speed=150.0, home=(0.0, 300.0, 300.0, 0.0))

#: The manipulator's error model is read from the table named after the robot, with these defaults.
ARM_TABLES: Mapping[str, AdeptSpec] = {"adept": AdeptSpec(), "rtx": RTX_ARM}

#: How many cameras each head model carries: the RTX one (§4.5), a stereo head two (§6.2; ``sim.stereo``).
HEAD_CAMERAS: Mapping[str, int] = {"rtx": 1, "stereo": 2, "adept": 2}


@dataclass(frozen=True)
class Disturbance:
    xy: float = 30.0     #: ± mm in x and y of each part's displacement from its nominal get
    yaw: float = 15.0    #: ± degrees of its turn


@dataclass(frozen=True)
class LineLayout:
    """Chapter 5's blocks in a line anywhere in the working area (§5.3.2, §5.5; ``sim.block_line``)."""

    area: tuple[float, float, float, float] = (-125.0, 125.0, 260.0, 440.0)   #: x0, x1, y0, y1 mm
    spacing: tuple[float, float] = (85.0, 100.0)   #: mm between neighbours' centres (drawn per gap)
    heading: float = 12.0    #: ± degrees of the line from the x axis
    yaw: float = 45.0        #: ± degrees of each block's turn (45: any, for a cube)


@dataclass(frozen=True)
class Tolerance:
    cube: float = 0.3    #: ± mm of each part's cube size


#: The ranges of the simulator's own fields (the types come from the dataclasses' defaults).
BOUNDS: Mapping[str, Mapping[str, Any]] = {
    "disturbance": {"xy": Bound(0.0, 200.0), "yaw": Bound(0.0, 180.0)},
    "tolerance": {"cube": Bound(0.0, math.inf)},
    "line": {"area": Bound(-2000.0, 2000.0), "spacing": Bound(1.0, 1000.0), "heading": Bound(0.0, 45.0),
             "yaw": Bound(0.0, 180.0)},
    "adept": {"repeatability": Bound(0.0, 10.0), "accuracy": Bound(0.0, 50.0), "speed": Bound(1.0, 2000.0),
              "home": Bound(-1000.0, 1000.0)},
    # the step: nothing may move more than a fraction of a cube per step (0.02 s at the 300 mm/s transit
    # is 6 mm, a fifth of a cube), and a run may cost at most ~8 times the default's 0.008 s (0.001 s)
    "physics": {"step": Bound(0.001, 0.02), "coarse": Bound(1, 100, integer=True), "mu_table": Bound(0.0, 5.0),
                "spin_lever": Bound(0.0, 100.0, lo_open=True), "mu_part": Bound(0.0, 5.0),
                "mu_finger": Bound(0.0, 5.0), "gravity": Bound(1.0, 1e5), "density": Bound(1e-9, 1e-3),
                "iterations": Bound(1, 200, integer=True), "level": Bound(1.0, 300.0)},
    "hand": {"finger_speed": Bound(1.0, 2000.0), "finger_length": Bound(1.0, 500.0),
             "palm": Bound(1.0, 1000.0), "marker": Bound(1.0, 1000.0)},
    "edge": {"height": Bound(1.0, 500.0), "clearance": Bound(0.0, 100.0), "stroke": Bound(1.0, 2000.0),
             "lifted": Bound(1.0, 1000.0)},
}

#: The top-level sections only the simulator reads.
SIM_KEYS = frozenset({"disturbance", "tolerance", "line", "adept", "rtx", "physics", "camera", "lamp", "overview",
                      "stereo", "fixed"})


@dataclass(frozen=True)
class CellSpec:
    """A parsed, validated cell file: the nominal cell and the simulator's own sections."""

    nominal: NominalCell
    disturbance: tuple[float, float]     #: (± mm in x and y, ± degrees of yaw)
    tolerance: float                     #: ± mm of each part's cube size
    adept: AdeptSpec = field(default_factory=AdeptSpec)     #: the manipulator's error model
    physics: Physics = field(default_factory=Physics)
    hand: HandGeometry = field(default_factory=HandGeometry)
    edge: EdgeGeometry = field(default_factory=EdgeGeometry)
    regrasp: RegraspTable | None = None
    optics: Optics = field(default_factory=Optics)
    raw: Mapping[str, Any] = field(default_factory=dict)   #: the parsed TOML, for derived cells (``with_tables``)
    line: LineLayout | None = None   #: ``[line]``: the parts laid in a line per seed (``sim.block_line``)

    # --- the nominal cell's values, by their old names --------------------
    @property
    def path(self) -> str:
        return self.nominal.path

    @property
    def name(self) -> str:
        return self.nominal.name

    @property
    def cube(self) -> float:
        return self.nominal.cube

    @property
    def gap(self) -> float:
        return self.nominal.gap

    @property
    def drop(self) -> float:
        return self.nominal.drop

    @property
    def locations(self) -> Mapping[str, tuple[float, float, float, float]]:
        return self.nominal.places

    @property
    def parts(self) -> Mapping[str, PartDesc]:
        return self.nominal.parts

    @property
    def devices(self) -> DeviceDecl:
        return self.nominal.devices

    @property
    def constants(self) -> dict[str, float]:
        return self.nominal.constants

    def with_parts(self, names) -> "CellSpec":
        """This cell with only the parts *names* on the table (a test of one acquisition)."""
        return replace(self, nominal=replace(self.nominal, parts={n: self.nominal.parts[n] for n in names}))

    def with_tables(self, **tables: Mapping[str, Any]) -> "CellSpec":
        """This cell with whole sections of the simulator's replaced (``camera={...}``), read and checked again."""
        raw = {**self.raw, **tables}
        for k in tables:
            if k not in SIM_KEYS:
                raise ValueError(f"with_tables replaces the simulator's sections only, not {k!r}")
        sim = _sim_sections(document_from_mapping(raw, self.path), self.nominal)
        return replace(sim, nominal=self.nominal, raw=raw)


def _sim_sections(doc: CellDocument, nom: NominalCell) -> CellSpec:
    r: Reader = doc.reader()
    d = doc.data
    for k in d:
        if k not in NOMINAL_KEYS and k not in SIM_KEYS:
            raise r.fail(k, f"unknown key (known: {', '.join(sorted(NOMINAL_KEYS | SIM_KEYS))})")
    dist = r.fill(Disturbance(), r.table(d, "disturbance"), "disturbance", BOUNDS["disturbance"])
    tol = r.fill(Tolerance(), r.table(d, "tolerance"), "tolerance", BOUNDS["tolerance"])
    if tol.cube > TOLERANCE_SHARE * nom.cube:
        raise r.fail("tolerance.cube", f"±{tol.cube:g} mm is not small beside the cube ({nom.cube:g} mm): "
                                       f"at most {TOLERANCE_SHARE:g} of it, {TOLERANCE_SHARE * nom.cube:g} mm")
    arm_key = nom.devices.manipulator
    for robot in ARM_TABLES:
        if robot in d and robot != arm_key:
            raise r.fail(robot, f"the {robot} does not manipulate in this cell (devices.manipulator is {arm_key!r})")
    arm = r.fill(ARM_TABLES[arm_key], r.table(d, arm_key), arm_key, BOUNDS["adept"])
    for h in nom.devices.heads:
        n = HEAD_CAMERAS[h.robot]
        if len(h.cameras) != n:
            raise r.fail(f"devices.heads.{h.robot}", f"the {h.robot} carries {n} camera{'s' if n > 1 else ''} "
                                                     f"in this cell's model, not {len(h.cameras)}")
    physics = r.fill(Physics(), r.table(d, "physics"), "physics", BOUNDS["physics"])
    h = nom.hand
    hand = r.fill(HandGeometry(open_width=h.open_width, finger_thickness=h.finger_thickness,
                               finger_width=h.finger_width, tip_length=h.tip_length),
                  r.table(d, "hand"), "hand", BOUNDS["hand"], shared=HAND_KEYS)
    if hand.tip_length >= hand.finger_length:
        raise r.fail("hand.tip_length", f"{hand.tip_length:g} mm: the white tip is longer than the finger "
                                        f"({hand.finger_length:g} mm)")
    e = nom.edge
    edge = r.fill(EdgeGeometry(fitted=e.fitted, length=e.length, thickness=e.thickness),
                  r.table(d, "edge"), "edge", BOUNDS["edge"], shared=EDGE_KEYS)
    regrasp = None if nom.regrasp is None else RegraspTable(nom.regrasp.x, nom.regrasp.y, nom.regrasp.height,
                                                            nom.regrasp.size)
    optics = parse_optics(doc, r)
    for name in nom.devices.fixed:
        if name not in optics.fixed:
            raise r.fail("devices.fixed", f"the fixed camera {name!r} has no [fixed.{name}] table saying where it stands")
    for name in optics.fixed:
        if name not in nom.devices.fixed:
            raise r.fail(f"fixed.{name}", f"no fixed camera {name!r} in [devices].fixed "
                                          f"({', '.join(nom.devices.fixed) or 'none'})")
    line = _line(r, d, nom)
    return CellSpec(nom, (dist.xy, dist.yaw), tol.cube, arm, physics, hand, edge, regrasp, optics, d, line)


def _line(r: Reader, d: Mapping[str, Any], nom: NominalCell) -> LineLayout | None:
    """``[line]``, checked: an area, and spacings that keep the blocks apart and fit in it."""
    if "line" not in d:
        return None
    line = r.fill(LineLayout(), r.table(d, "line"), "line", BOUNDS["line"])
    x0, x1, y0, y1 = line.area
    if len(line.area) != 4 or not (x0 < x1 and y0 < y1):
        raise r.fail("line.area", f"expected [x0, x1, y0, y1] with x0 < x1 and y0 < y1, got {list(line.area)}")
    lo, hi = line.spacing
    if len(line.spacing) != 2 or lo > hi:
        raise r.fail("line.spacing", f"expected [least, most] mm, got {list(line.spacing)}")
    if lo <= nom.cube * math.sqrt(2.0):
        raise r.fail("line.spacing", f"{lo:g} mm: blocks of {nom.cube:g} mm this close may touch (at most a "
                                     f"diagonal, {nom.cube * math.sqrt(2.0):.1f} mm, apart)")
    if 2.0 * lo + nom.cube > x1 - x0:
        raise r.fail("line.spacing", f"three blocks {lo:g} mm apart do not fit in the area's {x1 - x0:g} mm")
    if len(nom.parts) != 3:
        raise r.fail("line", f"a line layout lays three blocks, not {len(nom.parts)}")
    return line


def spec_of(doc: CellDocument) -> CellSpec:
    """The whole cell of a parsed document: the nominal cell and the simulator's sections, all checked."""
    return _sim_sections(doc, nominal_cell(doc))


def parse(text: str, path: str = "<cell>") -> CellSpec:
    """Parse and validate the text of a cell file."""
    return spec_of(parse_document(text, path))


def load(path: str | Path) -> CellSpec:
    """Read a cell file.

    The simulator is always told which file: where the bundled cells are, and
    which is the default, is decided once on the software side
    (``somass.data.default_cell()``, asked by the composition root).
    """
    return spec_of(read_document(path))
