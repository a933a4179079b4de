"""What the planner reads from a cell file: presentations, cube, gap, regrasp table (§4.1.3).

The planner is "designed to have as little knowledge as possible about the
details of the real world" (§4.1.2): it needs only how each part lies before
it is picked up (its *presentation*, ``[parts.bN].cubes``, in cube units in
the frame of ``bN.get``), the nominal get heights (to know when a
``zjustz`` is needed), the cube size, the padding gap, the size of the
small regrasp table (which parts are stable on it), and the jaw's opening and
finger size (``[hand]``: how much room a finger needs at a put-down).  The file is read with
:mod:`tomllib`; a bad field is reported by its dotted name.
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from somass.planner.pieces import BY_NAME, BY_PART, Cell, handedness, identify


#: mm left between an opened finger and a placed neighbour (the Adept's accuracy, part tolerance, drop error)
FINGER_CLEARANCE = 3.0


class CellFileError(Exception):
    """A cell file the planner cannot use: ``path: error: field 'x': message``."""

    def __init__(self, path: str, field: str | None, message: str):
        self.path, self.field = path, field
        super().__init__(f"{path}: error: " + (f"field '{field}': " if field else "") + message)


@dataclass(frozen=True)
class Presentation:
    """How part ``part`` (a ``piece``) lies on the table before it is picked up."""

    part: str
    piece: str
    cubes: tuple[Cell, ...]   #: in the frame of ``get``, cube units, bottom layer at z = 0
    get_z: float              #: the cell file's nominal get height, mm

    @property
    def grasped(self) -> Cell:
        """The cube the hand takes: the top cube (for ``zed``, the top cube over get's origin if any)."""
        top = max(c[2] for c in self.cubes)
        tops = sorted(c for c in self.cubes if c[2] == top)
        for c in tops:
            if (c[0], c[1]) == (0, 0):
                return c
        return tops[0]


@dataclass(frozen=True)
class PlannerCell:
    """The planner's view of a work cell."""

    path: str
    name: str
    cube: float
    gap: float
    table_size: tuple[float, float]
    presentations: dict[str, Presentation]  #: by part id b1 … b7
    open_width: float = 60.0       #: ``[hand].open_width``: jaw opening, mm between the inner faces
    finger_thickness: float = 8.0  #: ``[hand].finger_thickness``: along the closing axis, mm
    finger_width: float = 20.0     #: ``[hand].finger_width``: across the closing axis, mm

    @property
    def finger_gap(self) -> float:
        """The room (mm, face to face) a finger needs between the grasped cube and a placed neighbour.

        The pneumatic gripper is close-open only (§4.3), so at the put-down
        each finger sweeps from the grasped cube's face out to the open jaw's
        outer face: ``open_width/2 + finger_thickness - cube/2``, plus
        :data:`FINGER_CLEARANCE` for the arm's and the parts' errors.
        """
        return self.open_width / 2 + self.finger_thickness - self.cube / 2 + FINGER_CLEARANCE


def _num(path, field, v) -> float:
    if not isinstance(v, (int, float)) or isinstance(v, bool):
        raise CellFileError(path, field, f"must be a number, not {v!r}")
    return float(v)


def planner_cell_from_toml(data: dict, path: str = "<cell>") -> PlannerCell:
    cube = _num(path, "cube", data.get("cube", 30.0))
    gap = _num(path, "gap", data.get("gap", 2.0))
    if cube <= 0 or gap < 0:
        raise CellFileError(path, "cube" if cube <= 0 else "gap", "must be positive")
    rt = data.get("regrasp_table", {})
    size = rt.get("size", [50.0, 50.0]) if isinstance(rt, dict) else None
    if not isinstance(size, list) or len(size) != 2:
        raise CellFileError(path, "regrasp_table.size", "must be [x, y] in mm")
    table_size = (_num(path, "regrasp_table.size", size[0]), _num(path, "regrasp_table.size", size[1]))
    hand = data.get("hand", {})
    if not isinstance(hand, dict):
        raise CellFileError(path, "hand", "must be a table")
    jaw = {}
    for key, default in (("open_width", 60.0), ("finger_thickness", 8.0), ("finger_width", 20.0)):
        jaw[key] = _num(path, f"hand.{key}", hand.get(key, default))
        if jaw[key] <= 0:
            raise CellFileError(path, f"hand.{key}", "must be positive")
    if jaw["open_width"] <= cube:
        raise CellFileError(path, "hand.open_width", f"must be wider than the cube ({cube:g} mm)")
    parts = data.get("parts")
    if not isinstance(parts, dict):
        raise CellFileError(path, "parts", "the planner needs a [parts.bN] table for each of b1 … b7")
    pres: dict[str, Presentation] = {}
    for part, piece in sorted(BY_PART.items()):
        t = parts.get(part)
        f = f"parts.{part}"
        if not isinstance(t, dict):
            raise CellFileError(path, f, f"is missing (the planner needs every part's presentation; {part} is {piece.name})")
        if t.get("piece") != piece.name:
            raise CellFileError(path, f"{f}.piece", f"must be {piece.name!r} (plan56's part ids), not {t.get('piece')!r}")
        cubes = t.get("cubes")
        if (not isinstance(cubes, list) or not all(isinstance(c, list) and len(c) == 3
                                                   and all(isinstance(v, int) and not isinstance(v, bool) for v in c)
                                                   for c in cubes)):
            raise CellFileError(path, f"{f}.cubes", "must be a list of [x, y, z] integer cube coordinates")
        cells = tuple(tuple(c) for c in cubes)
        if len(set(cells)) != len(cells) or identify(cells) is None or (
                identify(cells) not in ("left", "right") and identify(cells) != piece.name):
            raise CellFileError(path, f"{f}.cubes", f"these cubes are not a {piece.name}")
        h = handedness(cells)
        if piece.name in ("left", "right") and h != handedness(BY_NAME[piece.name].cubes):
            raise CellFileError(path, f"{f}.cubes", f"this screw is the mirror image of {piece.name} "
                                                    f"(triple product {h:+d}; see somass/planner/pieces.py)")
        if min(c[2] for c in cells) != 0:
            raise CellFileError(path, f"{f}.cubes", "the bottom layer must be at z = 0 (resting on the table)")
        get = t.get("get")
        if not isinstance(get, list) or len(get) not in (3, 4):
            raise CellFileError(path, f"{f}.get", "must be [x, y, z] or [x, y, z, yaw]")
        pres[part] = Presentation(part, piece.name, cells, _num(path, f"{f}.get", get[2]))
    return PlannerCell(path, str(data.get("name", Path(path).stem)), cube, gap, table_size, pres, **jaw)


def load_planner_cell(path: str | Path) -> PlannerCell:
    p = str(path)
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise CellFileError(p, None, f"cannot read the cell file: {getattr(exc, 'strerror', None) or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise CellFileError(p, None, f"bad TOML: {exc}") from None
    return planner_cell_from_toml(data, p)


def default_cell_path() -> Path:
    """The cell ``somass check`` uses by default (plans/cells/default.toml)."""
    from somass.lang.locate import plans_dir

    return plans_dir() / "cells" / "default.toml"
