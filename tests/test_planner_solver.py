"""The exact-cover solver (§4.1.2 stage 1) against a slow reference written here.

The reference generates rotations its own way (closure of two quarter turns),
tries every combination of placements with ``itertools.product``, and counts
unique covers by canonicalising every labelled cover under every rotation and
mirror of the figure.  It shares nothing with the solver but the piece table.
"""
from __future__ import annotations

import glob
from pathlib import Path

import pytest

from somass.planner.pieces import BY_NAME, PIECES, handedness, identify
from somass.planner.shape import load_shape, parse_shape
from somass.planner.solver import Cover

ROOT = Path(__file__).resolve().parents[1]
SHAPES = sorted(glob.glob(str(ROOT / "plans" / "shapes" / "*.shape")))


# --- the reference ---------------------------------------------------------------
def _ref_rotations():
    def rx(p):
        return (p[0], -p[2], p[1])

    def rz(p):
        return (-p[1], p[0], p[2])

    basis = ((1, 0, 0), (0, 1, 0), (0, 0, 1))
    seen = {basis}
    frontier = [basis]
    while frontier:
        b = frontier.pop()
        for f in (rx, rz):
            nb = tuple(f(v) for v in b)
            if nb not in seen:
                seen.add(nb)
                frontier.append(nb)
    # each element maps the basis vectors; as a function on points:
    return [lambda p, b=b: tuple(p[0] * b[0][i] + p[1] * b[1][i] + p[2] * b[2][i] for i in range(3)) for b in seen]


def _norm(cells):
    m = [min(c[i] for c in cells) for i in range(3)]
    return frozenset((c[0] - m[0], c[1] - m[1], c[2] - m[2]) for c in cells)


def _ref_placements(piece, figure):
    out = set()
    for r in _ref_rotations():
        shape = _norm([r(c) for c in piece.cubes])
        for t in figure:
            for o in shape:
                moved = frozenset((c[0] + t[0] - o[0], c[1] + t[1] - o[1], c[2] + t[2] - o[2]) for c in shape)
                if moved <= figure:
                    out.add(moved)
    return sorted(out, key=sorted)


def reference(figure, pieces):
    """(labelled, unique) by brute force over all combinations."""
    figure = frozenset(figure)
    per_piece = [_ref_placements(p, figure) for p in pieces]
    labelled = []

    def extend(k, used, combo):
        # piece k in every placement disjoint from those already chosen
        if k == len(per_piece):
            if used == figure:
                labelled.append(tuple(combo))
            return
        for pl in per_piece[k]:
            if not pl & used:
                extend(k + 1, used | pl, combo + [pl])

    extend(0, frozenset(), [])
    names = [p.name for p in pieces]
    mirror_ok = all({"left": "right", "right": "left"}.get(n, n) in names for n in names)
    rots = _ref_rotations()
    maps = [(r, False) for r in rots] + ([(lambda p, r=r: r((-p[0], p[1], p[2])), True) for r in rots]
                                         if mirror_ok else [])
    sym = []
    for f, mir in maps:
        img = [f(c) for c in figure]
        m = [min(c[i] for c in img) for i in range(3)]
        if _norm(img) == _norm(figure) and _norm(figure) == figure:
            sym.append((f, mir, m))
    canon = set()
    for combo in labelled:
        keys = []
        for f, mir, m in sym:
            d = {}
            for name, cells in zip(names, combo):
                nm = {"left": "right", "right": "left"}.get(name, name) if mir else name
                d[nm] = tuple(sorted(tuple(f(c)[i] - m[i] for i in range(3)) for c in cells))
            keys.append(tuple(sorted(d.items())))
        canon.add(min(keys))
    return len(labelled), len(canon)


def _pieces(*names):
    return tuple(BY_NAME[n] for n in names)


STEP = "###\n###\n###\n\n##.\n##.\n##.\n"
SMALL = [
    # (figure text, pieces): small figures the reference can search exhaustively
    ("##\n##\n\n##\n##\n", ("left", "right")),        # no cover: two screws never make 2x2x2
    ("###\n###\n\n###\n###\n", ("ell", "left", "right")),
    ("###\n###\n\n###\n###\n", ("fork2", "fork3", "left")),
    ("##\n##\n\n##\n##\n\n##\n##\n\n##\n##\n", ("fork2", "fork3", "left", "zed")),
    ("###\n###\n\n#..\n...\n", ("l1ell", "ell")),
    (STEP, ("l1ell", "ell", "fork2", "fork3")),
    (STEP, ("l1ell", "ell", "left", "right")),
    (STEP, ("l1ell", "fork3", "left", "right")),
    (STEP, ("ell", "fork2", "zed", "right")),
]


@pytest.mark.parametrize("text,names", SMALL, ids=[f"{'+'.join(n)}-{i}" for i, (_, n) in enumerate(SMALL)])
def test_small_figures_match_reference(text, names):
    shape = parse_shape(text, "<small>", require_soma=False)
    pieces = _pieces(*names)
    cover = Cover(shape, pieces)
    lab = cover.labelled()
    uniq = cover.unique()
    ref_lab, ref_uniq = reference(shape.cells, pieces)
    assert (len(lab), len(uniq)) == (ref_lab, ref_uniq)
    assert len(set(lab)) == len(lab)
    assert sorted(cover.all_labelled_from_unique()) == sorted(lab)


def test_small_table_exercises_both_outcomes():
    """The table above must exercise something: covers with several unique solutions, and none."""
    counts = [reference(parse_shape(t, require_soma=False).cells, _pieces(*n)) for t, n in SMALL]
    assert any(u > 1 for _, u in counts)
    assert any(lab == 0 for lab, _ in counts)


def test_cube_counts():
    cover = Cover(load_shape(ROOT / "plans/shapes/cube.shape"))
    assert len(cover.symmetries) == 48
    uniq = cover.unique()
    assert len(uniq) == 240
    lab = cover.labelled()
    assert len(lab) == 11520 == len(set(lab))
    assert sorted(cover.all_labelled_from_unique()) == sorted(lab)
    assert cover.counts() == (11520, 240)


@pytest.mark.parametrize("path", [p for p in SHAPES if Path(p).stem != "cube"],   # the cube: test_cube_counts
                         ids=lambda p: Path(p).stem)
def test_every_figure_unique_against_orbits_of_plain_search(path):
    """Unique count by symmetry breaking == number of orbits of the plain (symmetry-free) search."""
    cover = Cover(load_shape(path))
    lab = cover.labelled()
    orbits = {min(cover.orbit(s)) for s in lab}
    uniq = cover.unique()
    assert len(uniq) == len(orbits) > 0
    assert {min(cover.orbit(s)) for s in uniq} == orbits
    assert cover.counts() == (len(lab), len(orbits))


@pytest.mark.parametrize("path", SHAPES, ids=lambda p: Path(p).stem)
def test_covers_are_covers(path):
    shape = load_shape(path)
    cover = Cover(shape)
    for masks in cover.unique(limit=5):
        sol = cover.solution(masks)
        cells = [c for p in sol.placements for c in p.cells]
        assert sorted(cells) == sorted(shape.cells)
        for p in sol.placements:
            assert identify(p.cells) == p.piece or p.piece in ("left", "right")
            assert handedness(p.cells) == {"left": -1, "right": 1}.get(p.piece, 0)


def test_no_solution_is_exhausted():
    # 27 cells in a 1-thick slab: the non-planar pieces can never fit.
    text = "name: slab\n" + "\n".join(["#########"] * 3) + "\n"
    cover = Cover(parse_shape(text))
    assert cover.unique() == [] and cover.labelled() == []


@pytest.mark.parametrize("cells,expected", [
    (((-1, -1, 0), (-1, 0, 0), (0, 0, 0), (0, 0, 1)), -1),   # b5 in the default cell: left
    (((-1, 1, 0), (-1, 0, 0), (0, 0, 0), (0, 0, 1)), 1),     # b7: right
    (((0, 0, 1), (0, 0, 0), (-1, 0, 0), (-1, -1, 0)), -1),   # the same chain walked backwards
    (((1, -1, 0), (1, 0, 0), (0, 0, 0), (0, 0, 1)), 1),      # b5 mirrored in x: right
])
def test_screw_handedness(cells, expected):
    assert handedness(cells) == expected
    assert identify(cells) in ("left", "right")


def test_piece_table():
    assert [p.part for p in PIECES] == [f"b{i}" for i in range(1, 8)]
    assert sum(p.size for p in PIECES) == 27
    assert handedness(BY_NAME["left"].cubes) == -1 and handedness(BY_NAME["right"].cubes) == 1
