"""Reading a cell file once: the bounded read, the TOML, and the nominal cell (docs/architecture.md §6; thesis §4.1.3, §4.3).

:func:`read_document` reads the file (at most :data:`MAX_BYTES`, a regular
file only), refuses nesting deeper than :data:`MAX_NESTING` before ``tomllib``
recurses into it, parses it and indexes where each key is written.
:func:`nominal_cell` validates the sections the software may know and returns
a :class:`~somass.cellfile.nominal.NominalCell`.  The simulator reads its own
sections from the same :class:`CellDocument` (``sim/cellfile.py``), so a
mistake anywhere in the file is reported once, with the same words, at its
line.

This module imports nothing of somass but the geometry and devices modules
and the bounded reader, so ``sim/`` may use it.
"""
from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Mapping

from somass.boundedread import ReadRefused, read_bounded_text
from somass.cellfile.errors import CellFileError
from somass.cellfile.locate import KeyIndex, deepest_nesting
from somass.cellfile.nominal import Coords, DeviceDecl, EdgeShape, HeadDecl, NominalCell, PartDesc, RegraspDesc
from somass.cellfile.schema import Bound, Reader, show
from somass.devices import HandShape

#: The largest cell file read (1 MiB): the bundled cells are 8 KB; more is a generated mistake or not a cell.
MAX_BYTES = 1 << 20
#: The deepest nesting of arrays and inline tables a cell needs is 2 (``cubes = [[0, 0, 0], …]``); 8 leaves room.
MAX_NESTING = 8
#: mm: a location's horizontal distance from the assembly robot's base (the origin) at most.  The AdeptOne
#: reaches 800 mm; the bundled cells use up to 650 mm; beyond 1000 mm is a typo, not a cell.
REACH = 1000.0
#: mm: the heights a location may have (the table top is z = 0; the Adept's home is 300 mm up).
HEIGHT = Bound(-100.0, 1000.0)
#: degrees: a location's yaw.
YAW = Bound(-360.0, 360.0)
#: mm: the nominal cube (the thesis's is 30 mm).
CUBE = Bound(0.0, 300.0, lo_open=True)
#: mm: zpcalc's put-down release height above the support.
DROP = Bound(0.0, 100.0)
#: cube units: how far a presentation's cube may be from get's origin; a Soma part spans at most 3 cubes.
CUBE_CELL = Bound(-10, 10, integer=True)
#: The most cubes a part may have (a Soma part has 3 or 4).
MAX_CUBES = 27
#: mm: the largest size of a hand or edge dimension.
SIZE = Bound(0.0, 1000.0, lo_open=True)

#: The robots a cell may name (thesis §4.3, §5.1, §6.2): the AdeptOne, the UMI RTX, and the precise arm
#: carrying chapter 6's stereo head in the default cell.
ROBOTS = ("adept", "rtx", "stereo")
#: The robots that can hold the hand, gripper and edge.
MANIPULATORS = ("adept", "rtx")

#: The keys the nominal cell owns in each table the simulator shares (it reads the rest of the table).
HAND_KEYS = frozenset({"open_width", "finger_thickness", "finger_width", "tip_length"})
EDGE_KEYS = frozenset({"fitted", "length", "thickness"})
#: The top-level keys the nominal cell reads; every other one belongs to the simulator.
NOMINAL_KEYS = frozenset({"name", "cube", "gap", "drop", "locations", "parts", "regrasp_table", "hand",
                          "edge", "devices"})

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*$")
_DEVICE = re.compile(r"^[A-Za-z_][A-Za-z0-9_-]*$")
_TOML_AT = re.compile(r"\s*\(at (?:line (\d+), column (\d+)|end of document)\)")
_LONG_INT = re.compile(r"[0-9][0-9_]{4000,}")


@dataclass(frozen=True)
class CellDocument:
    """A cell file's parsed TOML and where each key is written: what every reader of the file starts from."""

    path: str
    data: Mapping[str, Any]
    index: KeyIndex

    def reader(self) -> Reader:
        return Reader(self.path, self.index)


def parse_document(text: str, path: str = "<cell>") -> CellDocument:
    """Parse the text of a cell file; bad TOML, too deep a nesting or too long a number is located."""
    path = str(path)
    depth, line, col = deepest_nesting(text, MAX_NESTING)
    if depth > MAX_NESTING:
        raise CellFileError(path, f"arrays or tables nested {depth} deep (a cell needs at most {MAX_NESTING})",
                            None, line, col)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = _TOML_AT.search(str(exc))
        ln, cl = (int(m.group(1)), int(m.group(2))) if m and m.group(1) else (max(1, text.count("\n")), 1)
        raise CellFileError(path, f"bad TOML: {_TOML_AT.sub('', str(exc))}", None, ln, cl) from None
    except (ValueError, RecursionError, MemoryError) as exc:   # e.g. an integer of more than 4,300 digits
        m = _LONG_INT.search(text)
        ln, cl = (text.count("\n", 0, m.start()) + 1, m.start() - text.rfind("\n", 0, m.start())) if m else (1, 1)
        what = "a number too long to read" if m else f"cannot be read as TOML ({type(exc).__name__})"
        raise CellFileError(path, what, None, ln, cl) from None
    return CellDocument(path, data, KeyIndex.of(text))


def read_document(path: str | Path) -> CellDocument:
    """Read and parse the cell file *path* (a regular file of at most :data:`MAX_BYTES`)."""
    try:
        text = read_bounded_text(path, MAX_BYTES, "a cell file")
    except ReadRefused as exc:
        raise CellFileError(str(path), exc.message) from None
    return parse_document(text, str(path))


def document_from_mapping(data: Mapping[str, Any], path: str = "<cell>") -> CellDocument:
    """A document for an already parsed cell (tests, derived cells): errors name the field, with no line."""
    return CellDocument(str(path), data, KeyIndex())


# --- the nominal sections -------------------------------------------------------------
def _coords(r: Reader, v: Any, field: str) -> Coords:
    n = len(v) if isinstance(v, list) and len(v) in (3, 4) else 4
    got = r.numbers(v, n, field, what="4 numbers [x, y, z, yaw] (or 3, yaw 0; mm and degrees)")
    x, y, z = got[:3]
    yaw = got[3] if n == 4 else 0.0
    if math.hypot(x, y) > REACH:
        raise r.fail(field, f"({x:g}, {y:g}) is {math.hypot(x, y):.0f} mm from the robot's base, "
                            f"beyond its reach ({REACH:g} mm)")
    if not HEIGHT.admits(z):
        raise r.fail(field, f"z = {z:g} is outside {HEIGHT.describe()} mm")
    if not YAW.admits(yaw):
        raise r.fail(field, f"yaw = {yaw:g} is outside {YAW.describe()} degrees")
    return (x, y, z, yaw)


def _part(r: Reader, pname: str, tab: Any) -> PartDesc:
    where = f"parts.{pname}"
    if not isinstance(tab, Mapping):
        raise r.fail(where, f"expected a table, got {show(tab)}")
    for k in tab:
        if k not in ("piece", "get", "cubes"):
            raise r.fail(f"{where}.{k}", "unknown key (known: cubes, get, piece)")
    piece = tab.get("piece")
    if not isinstance(piece, str) or not piece:
        raise r.fail(f"{where}.piece", f"expected a piece name, got {show(piece)}")
    if "get" not in tab:
        raise r.fail(f"{where}.get", "missing (the part's nominal pick-up location [x, y, z, yaw])")
    get = _coords(r, tab["get"], f"{where}.get")
    raw = tab.get("cubes")
    if not isinstance(raw, list) or not raw:
        raise r.fail(f"{where}.cubes", "expected a non-empty list of [i, j, k] cube cells")
    if len(raw) > MAX_CUBES:
        raise r.fail(f"{where}.cubes", f"{len(raw)} cubes (a part has at most {MAX_CUBES})")
    cubes = []
    for n, c in enumerate(raw):
        if not (isinstance(c, list) and len(c) == 3 and all(isinstance(x, int) and not isinstance(x, bool) for x in c)):
            raise r.fail(f"{where}.cubes[{n}]", f"expected 3 integers [i, j, k], got {show(c)}")
        cubes.append(tuple(int(x) for x in r.numbers(c, 3, f"{where}.cubes[{n}]", CUBE_CELL)))
    if len(set(cubes)) != len(cubes):
        raise r.fail(f"{where}.cubes", "a cube is listed twice")
    if min(c[2] for c in cubes) != 0:
        raise r.fail(f"{where}.cubes", "the lowest cubes must have k = 0 (resting on the table)")
    return PartDesc(pname, piece, get, tuple(cubes))   # type: ignore[arg-type]


def _names(r: Reader, v: Any, field: str) -> tuple[str, ...]:
    if not isinstance(v, list) or not all(isinstance(x, str) and _DEVICE.match(x) for x in v):
        raise r.fail(field, f"expected a list of camera names, got {show(v)}")
    return tuple(v)


def devices_of(doc: CellDocument) -> DeviceDecl:
    """The ``[devices]`` section alone (the default rig when there is none)."""
    r, doc = doc.reader(), doc.data
    if "devices" not in doc:
        return DeviceDecl()
    t = r.table(doc, "devices")
    for k in t:
        if k not in ("manipulator", "heads", "fixed", "camera"):
            raise r.fail(f"devices.{k}", "unknown key (known: camera, fixed, heads, manipulator)")
    manip = t.get("manipulator", "adept")
    if manip not in MANIPULATORS:
        raise r.fail("devices.manipulator", f"expected one of {', '.join(MANIPULATORS)}, got {show(manip)}")
    heads = []
    for robot, cams in r.table(t, "heads", "devices.").items():
        field = f"devices.heads.{robot}"
        if robot not in ROBOTS:
            raise r.fail(field, f"no such robot (the robots: {', '.join(ROBOTS)})")
        if robot == manip:
            raise r.fail(field, f"the {robot} is the manipulator; it cannot also carry cameras")
        names = _names(r, cams, field)
        if not names:
            raise r.fail(field, "a head carries at least one camera")
        heads.append(HeadDecl(robot, names))
    fixed = _names(r, t.get("fixed", []), "devices.fixed")
    decl = DeviceDecl(manip, tuple(heads), fixed, None)
    seen: set[str] = set()
    for c in decl.cameras:
        if c in seen:
            raise r.fail("devices", f"two cameras are called {c!r}")
        seen.add(c)
    primary = t.get("camera")
    if primary is None:
        singles = [h.cameras[0] for h in heads if len(h.cameras) == 1]
        primary = singles[0] if len(singles) == 1 else None
    elif not isinstance(primary, str) or primary not in seen:
        raise r.fail("devices.camera", f"{show(primary)} is not one of the cell's cameras "
                                       f"({', '.join(decl.cameras) or 'it has none'})")
    return replace(decl, primary=primary)


def nominal_cell(doc: CellDocument) -> NominalCell:
    """The nominal cell of a parsed cell file, every field checked (see ``docs/cell.md``)."""
    r = doc.reader()
    d = doc.data
    name = d.get("name", Path(doc.path).stem)
    if not isinstance(name, str) or not name:
        raise r.fail("name", f"expected a string, got {show(name)}")
    if "cube" not in d:
        raise r.fail("cube", "missing (the nominal cube size in mm is required)")
    cube = r.number(d["cube"], "cube", CUBE)
    gap = r.number(d.get("gap", 2.0), "gap", Bound(0.0, cube, ))
    if gap >= cube:
        raise r.fail("gap", f"{gap:g} mm is not smaller than the cube ({cube:g} mm)")
    drop = r.number(d.get("drop", 1.0), "drop", DROP)
    places: dict[str, Coords] = {}
    for k, v in r.table(d, "locations").items():
        if not _NAME.match(k):
            raise r.fail(f"locations.{k}", "not a plan variable name")
        places[k] = _coords(r, v, f"locations.{k}")
    parts = {}
    for pname, tab in r.table(d, "parts", required=True).items():
        if not _NAME.match(pname):
            raise r.fail(f"parts.{pname}", "not a plan variable name")
        parts[pname] = _part(r, pname, tab)
        places.setdefault(f"{pname}.get", parts[pname].get)
    rg_tab = r.table(d, "regrasp_table")
    regrasp = None
    if "table" in places or rg_tab:
        tx, ty = (places["table"][0], places["table"][1]) if "table" in places else (RegraspDesc.x, RegraspDesc.y)
        regrasp = r.fill(RegraspDesc(x=tx, y=ty), rg_tab, "regrasp_table",
                         {"x": Bound(-REACH, REACH), "y": Bound(-REACH, REACH), "height": Bound(0.0, 1000.0),
                          "size": Bound(0.0, 2000.0, lo_open=True)})
        if "table" in places:
            tz = places["table"][2]
            if "height" in rg_tab and tz != 0 and abs(tz - regrasp.height) > 1e-9:
                raise r.fail("regrasp_table.height", f"{regrasp.height} disagrees with locations.table's z {tz}")
            regrasp = replace(regrasp, x=tx, y=ty, height=tz if tz > 0 else regrasp.height)
    hand_tab = r.table(d, "hand")
    hand = r.fill(HandShape(), {k: v for k, v in hand_tab.items() if k in HAND_KEYS}, "hand",
                  {k: SIZE for k in HAND_KEYS})
    if hand.open_width <= cube:
        raise r.fail("hand.open_width", f"{hand.open_width:g} mm: must be wider than the cube ({cube:g} mm)")
    edge_tab = r.table(d, "edge")
    edge = r.fill(EdgeShape(), {k: v for k, v in edge_tab.items() if k in EDGE_KEYS}, "edge",
                  {"length": SIZE, "thickness": SIZE})
    devices = devices_of(doc)
    return NominalCell(doc.path, name, cube, gap, drop, places, parts, regrasp, hand, edge, devices)


def load_cell(path: str | Path) -> NominalCell:
    """Read, parse and validate the cell file *path*: the one way the software reads a cell."""
    return nominal_cell(read_document(path))


def parse_cell(text: str, path: str = "<cell>") -> NominalCell:
    """:func:`load_cell` for text already read."""
    return nominal_cell(parse_document(text, path))
