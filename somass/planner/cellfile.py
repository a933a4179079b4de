"""What the planner reads from a cell file: presentations, cube, gap, regrasp table (§4.1.3).

The planner is "designed to have as little knowledge as possible about the
details of the real world" (§4.1.2): it needs only how each part lies before
it is picked up (its *presentation*, ``[parts.bN].cubes``, in cube units in
the frame of ``bN.get``), the nominal get heights (to know when a
``zjustz`` is needed), the cube size, the padding gap, the size of the
small regrasp table (which parts are stable on it), and the jaw's opening and
finger size (``[hand]``: how much room a finger needs at a put-down).  It is a
view of the nominal cell (:mod:`somass.cellfile`, the one loader): a bad field
is the loader's :class:`CellFileError`, at its line.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from somass.cellfile import (CellFileError, NominalCell, RegraspDesc, document_from_mapping, nominal_cell,
                             read_document)
from somass.cellfile.schema import Reader
from somass.planner.pieces import BY_NAME, BY_PART, Cell, handedness, identify

__all__ = ["CellFileError", "FINGER_CLEARANCE", "PlannerCell", "Presentation", "load_planner_cell", "planner_cell",
           "planner_cell_from_toml"]


#: mm left between an opened finger and a placed neighbour (the Adept's accuracy, part tolerance, drop error)
FINGER_CLEARANCE = 3.0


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


def planner_cell(cell: NominalCell, reader: Reader | None = None) -> PlannerCell:
    """The planner's view of a nominal cell; what the planner needs beyond it is checked here.

    Every part b1 … b7 of plan56 must be listed with its piece, and its
    presentation must be that piece (a screw not its mirror image).  A
    mistake is a :class:`CellFileError` at the part's line (when *reader*
    knows the file's text).
    """
    r = reader or Reader(cell.path)
    pres: dict[str, Presentation] = {}
    for part, piece in sorted(BY_PART.items()):
        f = f"parts.{part}"
        t = cell.parts.get(part)
        if t is None:
            raise r.fail(f, f"is missing (the planner needs every part's presentation; {part} is {piece.name})")
        if t.piece != piece.name:
            raise r.fail(f"{f}.piece", f"must be {piece.name!r} (plan56's part ids), not {t.piece!r}")
        cells = t.cubes
        if identify(cells) is None or (identify(cells) not in ("left", "right") and identify(cells) != piece.name):
            raise r.fail(f"{f}.cubes", f"these cubes are not a {piece.name}")
        h = handedness(cells)
        if piece.name in ("left", "right") and h != handedness(BY_NAME[piece.name].cubes):
            raise r.fail(f"{f}.cubes", f"this screw is the mirror image of {piece.name} "
                                       f"(triple product {h:+d}; see somass/planner/pieces.py)")
        pres[part] = Presentation(part, piece.name, cells, t.get[2])
    table_size = cell.regrasp.size if cell.regrasp is not None else RegraspDesc().size
    hand = cell.hand
    return PlannerCell(cell.path, cell.name, cell.cube, cell.gap, table_size, pres, open_width=hand.open_width,
                       finger_thickness=hand.finger_thickness, finger_width=hand.finger_width)


def planner_cell_from_toml(data: dict, path: str = "<cell>") -> PlannerCell:
    """The planner's view of an already parsed cell file (its errors name the field, with no line)."""
    doc = document_from_mapping(data, path)
    return planner_cell(nominal_cell(doc), doc.reader())


def load_planner_cell(path: str | Path) -> PlannerCell:
    """Read a cell file with the one loader and take the planner's view of it."""
    doc = read_document(path)
    return planner_cell(nominal_cell(doc), doc.reader())


def default_cell_path() -> Path:
    """The cell a command uses when it is given none: the bundled ``default`` (decided in :mod:`somass.data`)."""
    from somass.data import default_cell

    return default_cell()
