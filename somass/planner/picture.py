"""Isometric pictures of a figure or of a cover, coloured by piece (``somass show``).

The thesis shows its figures as drawings (figures 4-1, 4-2, 4-4); a user of
the planner needs the same to see *which* cover it found.  Each cube face
that is not shared with another cube is a polygon; the viewer looks along
−(1, −1, 1), so the visible faces are +x, −y and +z, and drawing cubes in
increasing ``x − y + z`` is a correct painter's order for a grid of cubes.
The exploded view pushes each piece away from the figure's centre so the
inner pieces show too.  matplotlib is imported only here, only when drawing.
"""
from __future__ import annotations

import math
from pathlib import Path

from somass.planner.pieces import BY_NAME, PIECE_NAMES
from somass.planner.shape import Shape
from somass.planner.solver import Solution

#: One colour per piece, in PIECES order (b1 … b7); a plain figure is wood grey.
COLOURS = {
    "l1ell": "#e6194b", "ell": "#3cb44b", "fork2": "#ffe119", "fork3": "#4363d8",
    "left": "#f58231", "zed": "#911eb4", "right": "#42d4f4", None: "#b0a080",
}
_R = (1 / math.sqrt(2), 1 / math.sqrt(2), 0.0)
_U = (-1 / math.sqrt(6), 1 / math.sqrt(6), 2 / math.sqrt(6))
# Visible faces: (neighbour direction, the face's four corners as offsets from the cube's min corner, shade)
_FACES = (
    ((0, 0, 1), ((0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)), 1.0),
    ((0, -1, 0), ((0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)), 0.8),
    ((1, 0, 0), ((1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1)), 0.62),
)


def _project(p) -> tuple[float, float]:
    return (p[0] * _R[0] + p[1] * _R[1] + p[2] * _R[2], p[0] * _U[0] + p[1] * _U[1] + p[2] * _U[2])


def _shade(colour: str, k: float) -> tuple[float, float, float]:
    c = colour.lstrip("#")
    return tuple(min(1.0, int(c[i:i + 2], 16) / 255 * k) for i in (0, 2, 4))  # type: ignore[return-value]


def _polygons(cubes: dict, offsets: dict | None = None):
    """(depth, corners, colour) for every exposed visible face; ``cubes`` maps cell → piece name or None."""
    out = []
    for cell, name in cubes.items():
        off = (offsets or {}).get(name, (0.0, 0.0, 0.0))
        base = (cell[0] + off[0], cell[1] + off[1], cell[2] + off[2])
        for n, corners, k in _FACES:
            nb = (cell[0] + n[0], cell[1] + n[1], cell[2] + n[2])
            if nb in cubes and (offsets is None or cubes[nb] == name):
                continue  # hidden by its neighbour (exploded: only a neighbour of the same piece hides it)
            pts = [_project((base[0] + a, base[1] + b, base[2] + c)) for a, b, c in corners]
            out.append((base[0] - base[1] + base[2], pts, _shade(COLOURS[name], k)))
    out.sort(key=lambda t: t[0])
    return out


def draw(shape: Shape, solution: Solution | None, path: str | Path, title: str | None = None,
         explode: float = 0.6) -> None:
    """Write a PNG: the assembled figure and, for a cover, an exploded view with a legend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch, Polygon

    if solution is None:
        cubes = {c: None for c in shape.cells}
        panels = [(cubes, None)]
    else:
        cubes = solution.grid()
        cx, cy, cz = (sum(c[i] for c in shape.cells) / len(shape.cells) for i in range(3))
        offsets = {}
        for p in solution.placements:
            px, py, pz = (sum(c[i] for c in p.cells) / len(p.cells) for i in range(3))
            offsets[p.piece] = (explode * (px - cx) * 2, explode * (py - cy) * 2, explode * (pz - cz) * 2)
        panels = [(cubes, None), (cubes, offsets)]
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 5), squeeze=False)
    for ax, (cubes_, offs) in zip(axes[0], panels):
        for _, pts, colour in _polygons(cubes_, offs):
            ax.add_patch(Polygon(pts, closed=True, facecolor=colour, edgecolor="black", linewidth=0.6))
        ax.autoscale_view()
        ax.set_aspect("equal")
        ax.axis("off")
        ax.set_title("exploded" if offs else "assembled", fontsize=10)
    if solution is not None:
        handles = [Patch(facecolor=COLOURS[n], edgecolor="black",
                         label=f"{BY_NAME[n].part} {n} ({BY_NAME[n].letter})") for n in PIECE_NAMES]
        fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(title or shape.name)
    fig.savefig(str(path), dpi=100)
    plt.close(fig)
