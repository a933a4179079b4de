"""Exact cover of a figure by the seven Soma-4 pieces (thesis §4.1.2, stage 1).

"A general solution is found in which the parts will fit into the final
assembly" (§4.1.2).  This is an exact-cover problem: every cell of the figure
covered once, every piece used once, each piece in any of its 24 rotations.

The method is bitmask backtracking.  The figure's cells are numbered bottom
layer first, and every placement of every piece (a rotation and a translation
that keep it inside the figure) is a bit mask, precomputed once.  The search
always fills the *lowest empty cell*: the cells below it are full, so any
placement that fits and covers it has that cell as its own lowest bit, and the
candidates are a short precomputed list.  That is the whole inner loop: an
``and`` and an ``or`` on Python integers.

Two counts (``somass solve``):

* **labelled** solutions: distinct assignments of pieces to the cells of the
  fixed figure;
* **unique** solutions: orbits of the labelled ones under the figure's own
  symmetry group G (rotations *and* mirror images that map the figure onto
  itself; a mirror swaps ``left`` and ``right``).

Unique solutions are found directly by symmetry breaking: one achiral piece is
restricted to one representative placement per orbit of G.  When a
representative's stabiliser H is trivial, each orbit of solutions meets the
restricted search exactly once; when H is not, the solutions found with that
representative are merged under H.  The labelled solutions are the orbits
expanded (or found by the plain search, which the tests compare).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from somass.planner.pieces import (
    MIRROR_NAME,
    PIECES,
    Cell,
    Piece,
    Matrix,
    apply,
    cube_group,
    is_mirror,
    orientations,
)
from somass.planner.shape import Shape



@dataclass(frozen=True)
class Placement:
    """One piece at one place in the figure: its cells in figure coordinates."""

    piece: str
    cells: tuple[Cell, ...]
    mask: int


@dataclass(frozen=True)
class Solution:
    """A cover: one placement per piece, in ``PIECES`` order (b1 … b7)."""

    placements: tuple[Placement, ...]

    @property
    def masks(self) -> tuple[int, ...]:
        return tuple(p.mask for p in self.placements)

    def cells_of(self, piece: str) -> tuple[Cell, ...]:
        for p in self.placements:
            if p.piece == piece:
                return p.cells
        raise KeyError(piece)

    def grid(self) -> dict[Cell, str]:
        """Cell → piece name."""
        return {c: p.piece for p in self.placements for c in p.cells}


@dataclass(frozen=True)
class Symmetry:
    """An element of the figure's symmetry group: matrix, translation, and cell permutation."""

    matrix: Matrix
    shift: Cell
    perm: tuple[int, ...]   # perm[i] = index of the image of cell i
    mirror: bool


class Cover:
    """Exact-cover solver for one figure.  Build once, ask many questions."""

    def __init__(self, shape: Shape, pieces: tuple[Piece, ...] = PIECES):
        """``pieces`` defaults to the Soma-4 set; a subset is for tests on small figures.

        Mirror images count as symmetries only when the piece set is closed
        under mirroring (a mirror maps ``left`` to ``right``).
        """
        self.shape = shape
        self.pieces = tuple(pieces)
        names = [p.name for p in self.pieces]
        self._mirror_closed = all(MIRROR_NAME[n] in names for n in names)
        self._mirrored_index = tuple(names.index(MIRROR_NAME[n]) if self._mirror_closed else k
                                     for k, n in enumerate(names))
        # Bottom layer first, then y, then x: the lowest-empty-cell rule then
        # builds the figure the way gravity would, which prunes well.
        self.cells: tuple[Cell, ...] = tuple(sorted(shape.cells, key=lambda c: (c[2], c[1], c[0])))
        self.index: dict[Cell, int] = {c: i for i, c in enumerate(self.cells)}
        self.full = (1 << len(self.cells)) - 1

    # --- precomputation ---------------------------------------------------
    @cached_property
    def placements(self) -> tuple[tuple[Placement, ...], ...]:
        """Every placement of every piece inside the figure, per piece in ``PIECES`` order."""
        out = []
        cellset = self.index
        for piece in self.pieces:
            found: dict[int, Placement] = {}
            for cells, _rots in orientations(piece.name):
                ox, oy, oz = cells[0]
                for fx, fy, fz in self.cells:
                    tx, ty, tz = fx - ox, fy - oy, fz - oz
                    moved = tuple(sorted((x + tx, y + ty, z + tz) for x, y, z in cells))
                    if all(c in cellset for c in moved):
                        mask = 0
                        for c in moved:
                            mask |= 1 << cellset[c]
                        found.setdefault(mask, Placement(piece.name, moved, mask))
            out.append(tuple(sorted(found.values(), key=lambda p: p.mask)))
        return tuple(out)

    @cached_property
    def _by_mask(self) -> tuple[dict[int, Placement], ...]:
        return tuple({p.mask: p for p in ps} for ps in self.placements)

    @cached_property
    def _by_low(self) -> tuple[tuple[tuple[int, ...], ...], ...]:
        """``_by_low[cell][piece]`` = masks of that piece whose lowest cell is ``cell``."""
        n = len(self.cells)
        table = [[[] for _ in self.pieces] for _ in range(n)]
        for k, ps in enumerate(self.placements):
            for p in ps:
                low = (p.mask & -p.mask).bit_length() - 1
                table[low][k].append(p.mask)
        return tuple(tuple(tuple(v) for v in row) for row in table)

    @cached_property
    def symmetries(self) -> tuple[Symmetry, ...]:
        """The figure's symmetry group G (identity first): rotations and mirrors mapping it onto itself."""
        target = set(self.cells)
        out = []
        for m in cube_group():
            if is_mirror(m) and not self._mirror_closed:
                continue
            img = [apply(m, c) for c in self.cells]
            shift = tuple(-min(c[i] for c in img) for i in range(3))
            moved = [(c[0] + shift[0], c[1] + shift[1], c[2] + shift[2]) for c in img]
            if set(moved) == target:
                out.append(Symmetry(m, shift, tuple(self.index[c] for c in moved), is_mirror(m)))  # type: ignore[arg-type]
        return tuple(out)

    # --- transforming solutions under G -------------------------------------
    @cached_property
    def _perm_tables(self) -> tuple[tuple[tuple[int, ...], ...], ...]:
        """Per symmetry, per 8-bit chunk of a mask: the permuted bits (a cell permutation as table look-ups)."""
        n = len(self.cells)
        chunks = (n + 7) // 8
        tables = []
        for g in self.symmetries:
            per = []
            for c in range(chunks):
                row = [0] * 256
                for byte in range(1, 256):
                    low = byte & -byte              # table[byte] = table[byte without its lowest bit] | that bit's image
                    i = c * 8 + low.bit_length() - 1
                    row[byte] = row[byte ^ low] | ((1 << g.perm[i]) if i < n else 0)
                per.append(tuple(row))
            tables.append(tuple(per))
        return tuple(tables)

    def _moved(self, gi: int, mask: int) -> int:
        out = 0
        for row in self._perm_tables[gi]:
            out |= row[mask & 255]
            mask >>= 8
        return out

    def transform_masks(self, g: Symmetry | int, masks: tuple[int, ...]) -> tuple[int, ...]:
        """The image of a cover (masks in ``PIECES`` order) under g; a mirror swaps the screws."""
        gi = g if isinstance(g, int) else self.symmetries.index(g)
        moved = [self._moved(gi, m) for m in masks]
        if self.symmetries[gi].mirror:
            return tuple(moved[self._mirrored_index[k]] for k in range(len(moved)))
        return tuple(moved)

    def solution(self, masks: tuple[int, ...]) -> Solution:
        return Solution(tuple(self._by_mask[k][m] for k, m in enumerate(masks)))

    def orbit(self, masks: tuple[int, ...]) -> list[tuple[int, ...]]:
        """The distinct images of a cover under G, the cover itself first."""
        seen: dict[tuple[int, ...], None] = {}
        for gi in range(len(self.symmetries)):
            seen.setdefault(self.transform_masks(gi, masks), None)
        return list(seen)

    # --- the search -----------------------------------------------------------
    def _search(self, filled: int, used: int, chosen: list[int], out: list, limit: int | None) -> None:
        """Depth-first: fill the lowest empty cell with each unused piece that fits there."""
        by_low = self._by_low
        full = self.full
        npieces = len(self.pieces)
        placed = [chosen[k] if used >> k & 1 else 0 for k in range(npieces)]
        append = out.append

        def rec(filled: int, used: int) -> bool:
            row = by_low[(~filled & (filled + 1)).bit_length() - 1]
            for k in range(npieces):
                bit = 1 << k
                if used & bit:
                    continue
                for m in row[k]:
                    if m & filled:
                        continue
                    placed[k] = m
                    f = filled | m
                    if f == full:
                        append(tuple(placed))
                        if limit is not None and len(out) >= limit:
                            return True
                    elif rec(f, used | bit):
                        return True
            return False

        if filled == full:
            append(tuple(placed))
        else:
            rec(filled, used)

    def labelled(self, limit: int | None = None) -> list[tuple[int, ...]]:
        """All labelled covers by plain search (no symmetry used), as mask tuples."""
        out: list[tuple[int, ...]] = []
        if sum(p.size for p in self.pieces) != len(self.cells):
            return out
        self._search(0, 0, [0] * len(self.pieces), out, limit)
        return out

    @cached_property
    def _breaker(self) -> tuple[int, list[tuple[int, tuple[int, ...]]]]:
        """The piece fixed for symmetry breaking and its representative placements with stabilisers.

        Only achiral pieces qualify (a mirror maps their placements to their
        own placements).  The piece with the fewest orbits is chosen; ties go
        to the larger piece (it constrains the rest more).
        """
        best = None
        for k, piece in enumerate(self.pieces):
            if MIRROR_NAME[piece.name] != piece.name:
                continue
            masks = [p.mask for p in self.placements[k]]
            todo = set(masks)
            reps = []
            for m in masks:
                if m not in todo:
                    continue
                images = [self._moved(gi, m) for gi in range(len(self.symmetries))]
                todo.difference_update(images)
                stab = tuple(gi for gi, im in enumerate(images) if im == m)
                reps.append((m, stab))
            key = (len(reps), -piece.size, k)
            if best is None or key < best[0]:
                best = (key, k, reps)
        if best is None:  # no achiral piece in a test subset: break nothing
            return -1, []
        return best[1], best[2]

    def unique(self, limit: int | None = None) -> list[tuple[int, ...]]:
        """One cover per orbit of G (its representative has the breaking piece at a representative placement)."""
        if sum(p.size for p in self.pieces) != len(self.cells):
            return []
        k, reps = self._breaker
        if k < 0:
            found = self.labelled()
            seen: set = set()
            out = []
            for f in found:
                key = min(self.orbit(f))
                if key not in seen:
                    seen.add(key)
                    out.append(f)
            return out[:limit] if limit else out
        chosen = [0] * len(self.pieces)
        result: list[tuple[int, ...]] = []
        for m, stab in reps:
            chosen[k] = m
            found: list[tuple[int, ...]] = []
            self._search(m, 1 << k, chosen, found, None if len(stab) > 1 else
                         (None if limit is None else limit - len(result)))
            if len(stab) > 1:
                seen: set[tuple[int, ...]] = set()
                for s in found:
                    key = min(self.transform_masks(h, s) for h in stab)
                    if key not in seen:
                        seen.add(key)
                        result.append(s)
            else:
                result.extend(found)
            if limit is not None and len(result) >= limit:
                return result[:limit]
        return result

    def stabiliser_size(self, masks: tuple[int, ...]) -> int:
        return sum(1 for gi in range(len(self.symmetries)) if self.transform_masks(gi, masks) == masks)

    def counts(self) -> tuple[int, int]:
        """(labelled, unique): unique by the symmetry-broken search, labelled by orbit–stabiliser."""
        uniq = self.unique()
        order = len(self.symmetries)
        return sum(order // self.stabiliser_size(s) for s in uniq), len(uniq)

    def all_labelled_from_unique(self) -> list[tuple[int, ...]]:
        """Every labelled cover, by expanding the unique ones' orbits."""
        out: list[tuple[int, ...]] = []
        for s in self.unique():
            out.extend(self.orbit(s))
        return out
