"""The seven Soma-4 pieces as tables of cube coordinates (thesis §4.1.1, figure 4-4).

The planner "uses an abstract representation of the shape of the part which
is independent of the actual size of the part.  A part is represented by a
list of triples [x, y, z] of space that the cubes occupy" (§4.1.2).  Here a
piece is such a table in cube units, plus its SOMASS name and its plan56 part
id (b1 l1ell, b2 ell, b3 fork2, b4 fork3, b5 left, b6 zed, b7 right).

The two screws are told apart by the *sign of the triple product* of their
cube chain, not by a picture: a screw is a chain of four cubes whose three
steps d1, d2, d3 are mutually orthogonal; ``d1 · (d2 × d3)`` is unchanged by
rotation and by walking the chain backwards, and flips under a mirror.

* ``left``  has triple product **−1**: e.g. (−1,−1,0)→(−1,0,0)→(0,0,0)→(0,0,1),
  the b5 presentation of the default cell (steps +y, +x, +z).
* ``right`` has triple product **+1**: e.g. (−1,1,0)→(−1,0,0)→(0,0,0)→(0,0,1),
  the b7 presentation (steps −y, +x, +z).

Rotations are the 24 proper signed-permutation matrices; mirrors the other 24
of the full cube group.  Everything is pure Python integers: the planner path
stays cheap to import (``somass plan`` as a process is a benchmark).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from itertools import permutations, product

Cell = tuple[int, int, int]
Matrix = tuple[tuple[int, int, int], tuple[int, int, int], tuple[int, int, int]]


@dataclass(frozen=True)
class Piece:
    """One Soma-4 piece: its SOMASS name, Soma letter, plan56 part id and cubes."""

    name: str
    letter: str
    part: str
    cubes: tuple[Cell, ...]

    @property
    def size(self) -> int:
        return len(self.cubes)


#: The Soma-4 set in plan56's part order (§4.1.3).  Coordinates are one
#: arbitrary orientation; the solver tries all 24.
PIECES: tuple[Piece, ...] = (
    Piece("l1ell", "V", "b1", ((0, 0, 0), (1, 0, 0), (0, 1, 0))),
    Piece("ell", "L", "b2", ((0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 1, 0))),
    Piece("fork2", "T", "b3", ((0, 0, 0), (1, 0, 0), (2, 0, 0), (1, 1, 0))),
    Piece("fork3", "P", "b4", ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1))),
    Piece("left", "A", "b5", ((-1, -1, 0), (-1, 0, 0), (0, 0, 0), (0, 0, 1))),
    Piece("zed", "Z", "b6", ((0, 0, 0), (1, 0, 0), (1, 1, 0), (2, 1, 0))),
    Piece("right", "B", "b7", ((-1, 1, 0), (-1, 0, 0), (0, 0, 0), (0, 0, 1))),
)

PIECE_NAMES: tuple[str, ...] = tuple(p.name for p in PIECES)
BY_NAME: dict[str, Piece] = {p.name: p for p in PIECES}
BY_PART: dict[str, Piece] = {p.part: p for p in PIECES}

#: What a mirror image does to the labels: it swaps the screws (§4.1.1).
MIRROR_NAME: dict[str, str] = {n: n for n in PIECE_NAMES} | {"left": "right", "right": "left"}


def _det(m: Matrix) -> int:
    (a, b, c), (d, e, f), (g, h, i) = m
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)


@lru_cache(maxsize=None)
def cube_group() -> tuple[Matrix, ...]:
    """The 48 signed permutation matrices, the 24 rotations first (identity at 0)."""
    mats: list[Matrix] = []
    for perm in permutations(range(3)):
        for signs in product((1, -1), repeat=3):
            rows = []
            for r in range(3):
                row = [0, 0, 0]
                row[perm[r]] = signs[r]
                rows.append(tuple(row))
            mats.append(tuple(rows))  # type: ignore[arg-type]
    ident = ((1, 0, 0), (0, 1, 0), (0, 0, 1))
    rot = sorted((m for m in mats if _det(m) == 1), key=lambda m: (m != ident, m))
    mir = sorted(m for m in mats if _det(m) == -1)
    return tuple(rot + mir)


def rotations() -> tuple[Matrix, ...]:
    """The 24 proper rotations of the cube (det +1)."""
    return cube_group()[:24]


def is_mirror(m: Matrix) -> bool:
    return _det(m) == -1


def apply(m: Matrix, c: Cell) -> Cell:
    return (
        m[0][0] * c[0] + m[0][1] * c[1] + m[0][2] * c[2],
        m[1][0] * c[0] + m[1][1] * c[1] + m[1][2] * c[2],
        m[2][0] * c[0] + m[2][1] * c[1] + m[2][2] * c[2],
    )


def matmul(a: Matrix, b: Matrix) -> Matrix:
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))  # type: ignore[return-value]


def transpose(m: Matrix) -> Matrix:
    return tuple(tuple(m[j][i] for j in range(3)) for i in range(3))  # type: ignore[return-value]


def normalise(cells) -> tuple[Cell, ...]:
    """Translate so the minimum corner is the origin; sorted, so equal shapes compare equal."""
    cells = list(cells)
    mx = min(c[0] for c in cells)
    my = min(c[1] for c in cells)
    mz = min(c[2] for c in cells)
    return tuple(sorted((c[0] - mx, c[1] - my, c[2] - mz) for c in cells))


def triple_product(chain) -> int:
    """``d1 · (d2 × d3)`` of a four-cube chain's three steps (±1 for a screw, 0 otherwise)."""
    p = [tuple(c) for c in chain]
    d = [tuple(p[i + 1][k] - p[i][k] for k in range(3)) for i in range(3)]
    (a1, a2, a3), (b1, b2, b3), (c1, c2, c3) = d
    cross = (b2 * c3 - b3 * c2, b3 * c1 - b1 * c3, b1 * c2 - b2 * c1)
    return a1 * cross[0] + a2 * cross[1] + a3 * cross[2]


def _adjacent(a: Cell, b: Cell) -> bool:
    return sum(abs(a[i] - b[i]) for i in range(3)) == 1


def chain_of(cells) -> tuple[Cell, ...] | None:
    """The cubes of a 4-cube piece as a path, if they form one (start at an end cube)."""
    cells = [tuple(c) for c in cells]
    if len(cells) != 4:
        return None
    deg = {c: sum(_adjacent(c, o) for o in cells if o != c) for c in cells}
    ends = sorted(c for c in cells if deg[c] == 1)
    if len(ends) != 2 or any(d > 2 for d in deg.values()):
        return None
    path = [ends[0]]
    while len(path) < 4:
        nxt = [o for o in cells if o not in path and _adjacent(path[-1], o)]
        if len(nxt) != 1:
            return None
        path.append(nxt[0])
    return tuple(path)


def handedness(cells) -> int:
    """−1 for ``left``, +1 for ``right``, 0 for a piece that is not a screw."""
    ch = chain_of(cells)
    return 0 if ch is None else triple_product(ch)


@lru_cache(maxsize=None)
def orientations(name: str) -> tuple[tuple[tuple[Cell, ...], tuple[int, ...]], ...]:
    """The distinct orientations of a piece: (normalised cells, indices of rotations giving them).

    Several rotations give the same cell set when the piece has rotational
    symmetry; regrasp planning may pick any of them, so all are kept.
    """
    piece = BY_NAME[name]
    seen: dict[tuple[Cell, ...], list[int]] = {}
    for i, r in enumerate(rotations()):
        key = normalise(apply(r, c) for c in piece.cubes)
        seen.setdefault(key, []).append(i)
    return tuple((k, tuple(v)) for k, v in seen.items())


def identify(cells) -> str | None:
    """The piece name whose shape (up to rotation) these cubes have, or None."""
    key = normalise(cells)
    for p in PIECES:
        if any(key == o for o, _ in orientations(p.name)):
            return p.name
    return None
