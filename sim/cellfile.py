"""Cell files: the TOML description of a work cell (DESIGN §6; thesis §4.1.3, §4.3).

A cell file gives the *nominal* cell a plan is written against (locations,
parts and how they lie, cube size, gap) and the *ranges* the simulator draws
the truth from (disturbances, tolerances, robot errors, camera placement).
The schema is documented in ``plans/cells/default.toml`` and
``docs/cell.md``.

Every mistake names the file and the field, and never a traceback::

    plans/cells/x.toml: field parts.b4.get: expected 4 numbers [x, y, z, yaw]

The ``[camera]``, ``[lamp]`` and other camera tables are kept as they are in
:attr:`CellSpec.raw` for the camera engineer's ``sim.rig``.
"""
from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from sim.config import EdgeGeometry, HandGeometry, Physics, RegraspTable

DEFAULT_CELL = Path(__file__).resolve().parents[1] / "plans" / "cells" / "default.toml"


class CellError(ValueError):
    """A bad cell file; the message names the file and the field."""


@dataclass(frozen=True)
class PartSpec:
    """One part as the cell file lists it: its piece, nominal get location and presentation."""

    name: str
    piece: str
    get: tuple[float, float, float, float]
    cubes: tuple[tuple[int, int, int], ...]


@dataclass(frozen=True)
class AdeptSpec:
    repeatability: float = 0.025     #: mm (§4.3: the AdeptOne)
    accuracy: float = 0.3            #: mm, amplitude of the smooth accuracy field
    speed: float = 200.0             #: mm/s, the default speed
    home: tuple[float, float, float, float] = (0.0, 300.0, 300.0, 0.0)


@dataclass(frozen=True)
class CellSpec:
    """A parsed, validated cell file."""

    path: str
    name: str
    cube: float
    gap: float
    drop: float
    locations: dict[str, tuple[float, float, float, float]]
    parts: dict[str, PartSpec]
    regrasp: RegraspTable | None
    disturbance: tuple[float, float]     #: (± mm in x and y, ± degrees of yaw)
    tolerance: float                     #: ± mm of each part's cube size
    adept: AdeptSpec = field(default_factory=AdeptSpec)
    physics: Physics = field(default_factory=Physics)
    hand: HandGeometry = field(default_factory=HandGeometry)
    edge: EdgeGeometry = field(default_factory=EdgeGeometry)
    raw: dict[str, Any] = field(default_factory=dict)

    @property
    def constants(self) -> dict[str, float]:
        return {"cube": self.cube, "gap": self.gap, "drop": self.drop}


class _Reader:
    def __init__(self, path: str):
        self.path = path

    def fail(self, where: str, msg: str) -> CellError:
        return CellError(f"{self.path}: field {where}: {msg}")

    def number(self, tab: dict, key: str, where: str, default: float | None = None, positive: bool = False) -> float:
        if key not in tab:
            if default is None:
                raise self.fail(f"{where}{key}", "missing (a number is required)")
            return default
        v = tab[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self.fail(f"{where}{key}", f"expected a number, got {v!r}")
        if positive and v <= 0:
            raise self.fail(f"{where}{key}", f"expected a positive number, got {v!r}")
        return float(v)

    def numbers(self, v: Any, n: int, where: str, what: str = "") -> tuple[float, ...]:
        ok = (isinstance(v, list) and len(v) == n
              and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v))
        if not ok:
            raise self.fail(where, f"expected {n} numbers{(' ' + what) if what else ''}, got {v!r}")
        return tuple(float(x) for x in v)

    def table(self, doc: dict, key: str, where: str = "", required: bool = False) -> dict:
        if key not in doc:
            if required:
                raise self.fail(f"{where}{key}", "missing table")
            return {}
        v = doc[key]
        if not isinstance(v, dict):
            raise self.fail(f"{where}{key}", f"expected a table, got {v!r}")
        return v

    def dataclass_table(self, cls, tab: dict, where: str, base=None):
        """Fill a frozen dataclass's numeric fields from *tab*, naming any bad or unknown key."""
        obj = base if base is not None else cls()
        known = {f.name: f for f in fields(cls)}
        kw = {}
        for k, v in tab.items():
            if k not in known:
                raise self.fail(f"{where}.{k}", f"unknown key (known: {', '.join(sorted(known))})")
            cur = getattr(obj, k)
            if isinstance(cur, bool):
                if not isinstance(v, bool):
                    raise self.fail(f"{where}.{k}", f"expected true or false, got {v!r}")
                kw[k] = v
            elif isinstance(cur, tuple):
                kw[k] = self.numbers(v, len(cur), f"{where}.{k}")
            elif isinstance(cur, int):
                if isinstance(v, bool) or not isinstance(v, int) or v <= 0:
                    raise self.fail(f"{where}.{k}", f"expected a positive integer, got {v!r}")
                kw[k] = v
            else:
                kw[k] = self.number(tab, k, f"{where}.", positive=True)
        return replace(obj, **kw)


_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*$")


def parse(text: str, path: str = "<cell>") -> CellSpec:
    """Parse and validate the text of a cell file."""
    r = _Reader(path)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"\(at line (\d+), column (\d+)\)", str(exc))
        where = f"{m.group(1)}:{m.group(2)}:" if m else ""
        msg = re.sub(r"\s*\(at line \d+, column \d+\)", "", str(exc))
        raise CellError(f"{path}:{where} error: {msg}") from None
    name = doc.get("name", Path(path).stem)
    if not isinstance(name, str):
        raise r.fail("name", f"expected a string, got {name!r}")
    cube = r.number(doc, "cube", "", positive=True)
    gap = r.number(doc, "gap", "", default=2.0)
    if gap < 0:
        raise r.fail("gap", "expected a number >= 0")
    drop = r.number(doc, "drop", "", default=1.0)
    locs = {}
    for k, v in r.table(doc, "locations", required=True).items():
        if not _NAME.match(k):
            raise r.fail(f"locations.{k}", "not a plan variable name")
        locs[k] = r.numbers(v, 4, f"locations.{k}", "[x, y, z, yaw]")
    parts = {}
    for pname, tab in r.table(doc, "parts", required=True).items():
        where = f"parts.{pname}"
        if not isinstance(tab, dict):
            raise r.fail(where, "expected a table")
        piece = tab.get("piece")
        if not isinstance(piece, str) or not piece:
            raise r.fail(f"{where}.piece", f"expected a piece name, got {piece!r}")
        if "get" not in tab:
            raise r.fail(f"{where}.get", "missing [x, y, z, yaw]")
        get = r.numbers(tab["get"], 4, f"{where}.get", "[x, y, z, yaw]")
        cubes_raw = tab.get("cubes")
        if not isinstance(cubes_raw, list) or not cubes_raw:
            raise r.fail(f"{where}.cubes", "expected a non-empty list of [i, j, k] cube cells")
        cubes = []
        for n, c in enumerate(cubes_raw):
            if not (isinstance(c, list) and len(c) == 3 and all(isinstance(x, int) and not isinstance(x, bool) for x in c)):
                raise r.fail(f"{where}.cubes[{n}]", f"expected 3 integers [i, j, k], got {c!r}")
            cubes.append(tuple(c))
        if len(set(cubes)) != len(cubes):
            raise r.fail(f"{where}.cubes", "a cube is listed twice")
        if min(c[2] for c in cubes) != 0:
            raise r.fail(f"{where}.cubes", "the lowest cubes must have k = 0 (resting on the table)")
        parts[pname] = PartSpec(pname, piece, get, tuple(cubes))
        locs.setdefault(f"{pname}.get", get)
    rg_tab = r.table(doc, "regrasp_table")
    regrasp = None
    if "table" in locs or rg_tab:
        tx, ty = (locs["table"][0], locs["table"][1]) if "table" in locs else (RegraspTable.x, RegraspTable.y)
        regrasp = RegraspTable(x=tx, y=ty)
        regrasp = r.dataclass_table(RegraspTable, {k: v for k, v in rg_tab.items()}, "regrasp_table", regrasp)
        if "table" in locs:
            tz = locs["table"][2]
            if "height" in rg_tab and tz != 0 and abs(tz - regrasp.height) > 1e-9:
                raise r.fail("regrasp_table.height", f"{regrasp.height} disagrees with locations.table's z {tz}")
            regrasp = replace(regrasp, x=tx, y=ty, height=tz if tz > 0 else regrasp.height)
    dist = r.table(doc, "disturbance")
    disturbance = (r.number(dist, "xy", "disturbance.", default=30.0), r.number(dist, "yaw", "disturbance.", default=15.0))
    if disturbance[0] < 0 or disturbance[1] < 0:
        raise r.fail("disturbance", "ranges must be >= 0")
    tol = r.table(doc, "tolerance")
    tolerance = r.number(tol, "cube", "tolerance.", default=0.3)
    adept = r.dataclass_table(AdeptSpec, r.table(doc, "adept"), "adept")
    physics = r.dataclass_table(Physics, r.table(doc, "physics"), "physics")
    hand = r.dataclass_table(HandGeometry, r.table(doc, "hand"), "hand")
    edge = r.dataclass_table(EdgeGeometry, r.table(doc, "edge"), "edge")
    return CellSpec(path=path, name=name, cube=cube, gap=gap, drop=drop, locations=locs, parts=parts,
                    regrasp=regrasp, disturbance=disturbance, tolerance=tolerance, adept=adept,
                    physics=physics, hand=hand, edge=edge, raw=doc)


def load(path: str | Path | None = None) -> CellSpec:
    """Read a cell file (the default cell when *path* is None)."""
    p = Path(path) if path is not None else DEFAULT_CELL
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CellError(f"{p}: error: no such cell file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CellError(f"{p}: error: cannot read the cell file ({exc})") from None
    return parse(text, str(path) if path is not None else str(p))
