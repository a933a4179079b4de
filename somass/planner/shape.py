"""Target figures: the ``.shape`` file format (thesis §4.1.2; docs/shapes.md).

"The planner is told the final shape of an assembly" (§4.1.2).  A shape file
says it layer by layer, in the way one would sketch a Soma figure:

* an optional ``name: chair`` line; ``;`` starts a comment to end of line;
* layers of ``#`` (filled) and ``.`` (empty) rows, separated by blank lines;
* the **bottom layer first**; in a layer the first row is the largest y
  (north) and x increases to the right.

A figure must use the whole Soma-4 set (27 cells) and be one face-connected
solid.  Every error names ``FILE:LINE[:COL]`` so a user can find it; the CLI
prints it and exits 2 (never a traceback).  A file is read through
:func:`somass.boundedread.read_bounded` (at most
:data:`~somass.lang.limits.MAX_SHAPE_BYTES`; devices, FIFOs and directories
refused by name), so no path can make the loader read without end.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from pathlib import Path

from somass.boundedread import ReadRefused, read_bounded_text
from somass.lang.limits import MAX_SHAPE_BYTES
from somass.planner.pieces import Cell

TOTAL_CELLS = 27  #: the Soma-4 set: 3 + 6 × 4 cubes


class ShapeError(Exception):
    """A bad shape file, located at ``path:line[:col]``."""

    def __init__(self, path: str, line: int, message: str, col: int | None = None):
        self.path, self.line, self.col, self.message = path, line, col, message
        where = f"{path}:{line}" + (f":{col}" if col is not None else "")
        super().__init__(f"{where}: error: {message}")


@dataclass(frozen=True)
class Shape:
    """A target figure: its name and its cells (x, y, z in cube units, z up, min corner 0)."""

    name: str
    cells: tuple[Cell, ...]
    source: str = "<string>"

    @property
    def extent(self) -> tuple[int, int, int]:
        return tuple(max(c[i] for c in self.cells) + 1 for i in range(3))  # type: ignore[return-value]

    def to_text(self) -> str:
        """The figure in the ``.shape`` format (round-trips through :func:`parse_shape`)."""
        nx, ny, nz = self.extent
        filled = set(self.cells)
        lines = [f"name: {self.name}"]
        for z in range(nz):
            lines.append("")
            for y in reversed(range(ny)):
                lines.append("".join("#" if (x, y, z) in filled else "." for x in range(nx)))
        return "\n".join(lines) + "\n"


def parse_shape(text: str, source: str = "<string>", require_soma: bool = True) -> Shape:
    """Parse a ``.shape`` text.  Raises :class:`ShapeError` naming the line."""
    if len(text) > MAX_SHAPE_BYTES:
        raise ShapeError(source, 1, f"the figure is too large ({len(text)} characters; a shape is at most "
                                    f"{MAX_SHAPE_BYTES} bytes)", 1)
    name: str | None = None
    layers: list[list[tuple[int, str]]] = []  # per layer: (line number, row text)
    current: list[tuple[int, str]] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split(";", 1)[0].rstrip()
        stripped = line.strip()
        if not stripped:
            if current and not raw.strip():   # a truly blank line ends a layer; a comment line does not
                layers.append(current)
                current = []
            continue
        if stripped.lower().startswith("name:"):
            if layers or current:
                raise ShapeError(source, lineno, "'name:' must come before the first layer", 1)
            if name is not None:
                raise ShapeError(source, lineno, "the figure is named twice", 1)
            name = stripped[5:].strip()
            if not name:
                raise ShapeError(source, lineno, "'name:' has no name after it", 1)
            continue
        indent = len(line) - len(line.lstrip())
        for col, ch in enumerate(line.strip(), start=indent + 1):
            if ch not in "#.":
                raise ShapeError(source, lineno, f"unknown character {ch!r} (rows use '#' filled and '.' empty)", col)
        current.append((lineno, stripped))
    if current:
        layers.append(current)
    if not layers:
        raise ShapeError(source, max(1, len(text.splitlines())), "no layers: the file has no rows of '#' and '.'")
    width = len(layers[0][0][1])
    depth = len(layers[0])
    for li, layer in enumerate(layers, start=1):
        for lineno, row in layer:
            if len(row) != width:
                raise ShapeError(
                    source, lineno, f"ragged row: {len(row)} characters wide, the first row is {width}", len(row) + 1
                )
        if len(layer) != depth:
            raise ShapeError(
                source, layer[0][0], f"layer {li} has {len(layer)} rows, the first layer has {depth}"
            )
    cells: list[Cell] = []
    where: dict[Cell, int] = {}
    for z, layer in enumerate(layers):
        for r, (lineno, row) in enumerate(layer):
            y = depth - 1 - r
            for x, ch in enumerate(row):
                if ch == "#":
                    cells.append((x, y, z))
                    where[(x, y, z)] = lineno
    first_line = layers[0][0][0]
    if not cells:
        raise ShapeError(source, first_line, "the figure is empty (no '#')")
    if require_soma and len(cells) != TOTAL_CELLS:
        raise ShapeError(
            source, first_line,
            f"the figure has {len(cells)} cells; a Soma-4 figure uses the whole set, {TOTAL_CELLS}",
        )
    comps = components(cells)
    if len(comps) > 1:
        small = min(comps, key=lambda c: (len(c), min(c)))
        c0 = min(small, key=lambda c: where[c])
        raise ShapeError(
            source, where[c0],
            f"the figure is in {len(comps)} disconnected pieces (this one has {len(small)} cells, "
            f"starting at x={c0[0]}, y={c0[1]}, z={c0[2]})",
            c0[0] + 1,
        )
    # Shift so the minimum corner is the origin (layers may have empty margins).
    mx, my, mz = (min(c[i] for c in cells) for i in range(3))
    cells = sorted((c[0] - mx, c[1] - my, c[2] - mz) for c in cells)
    return Shape(name or Path(source).stem or "figure", tuple(cells), source)


def components(cells) -> list[set[Cell]]:
    """Face-connected components of a set of cells."""
    todo = set(cells)
    out: list[set[Cell]] = []
    while todo:
        start = min(todo)
        seen = {start}
        q = deque([start])
        todo.discard(start)
        while q:
            x, y, z = q.popleft()
            for n in ((x + 1, y, z), (x - 1, y, z), (x, y + 1, z), (x, y - 1, z), (x, y, z + 1), (x, y, z - 1)):
                if n in todo:
                    todo.discard(n)
                    seen.add(n)
                    q.append(n)
        out.append(seen)
    return out


def load_shape(path: str | Path) -> Shape:
    """Read and parse a shape file; an unreadable file is a :class:`ShapeError` too."""
    try:
        text = read_bounded_text(Path(path), MAX_SHAPE_BYTES, "a shape")
    except ReadRefused as exc:
        raise ShapeError(str(path), 1, f"cannot read the file: {exc.message}") from None
    return parse_shape(text, str(path))
