"""What ``somass solve`` prints: counts, and covers drawn layer by layer (thesis §4.1.2, stage 1).

A cover is printed the way a shape file is written (bottom layer first,
north row first) with each cell's Soma letter, so a user can build it by
hand; ``--json`` gives the same as data, cells per part id.
"""
from __future__ import annotations

from dataclasses import dataclass

from somass.planner.pieces import BY_NAME, PIECES
from somass.planner.shape import Shape
from somass.planner.solver import Cover, Solution


@dataclass(frozen=True)
class SolveResult:
    """The outcome of ``somass solve``: counts and the unique covers found."""

    shape: Shape
    group_order: int
    unique: tuple[Solution, ...]
    labelled: int
    complete: bool   #: False when --limit stopped the search early

    def as_dict(self, with_solutions: bool = True) -> dict:
        d = {
            "figure": self.shape.name,
            "cells": len(self.shape.cells),
            "symmetry_group_order": self.group_order,
            "unique": len(self.unique),
            "labelled": self.labelled,
            "complete": self.complete,
        }
        if with_solutions:
            d["solutions"] = [
                {BY_NAME[p.piece].part: [list(c) for c in p.cells] for p in s.placements} for s in self.unique
            ]
        return d


def solve(shape: Shape, limit: int | None = None) -> SolveResult:
    """Unique covers (up to ``limit``) and, when the search was complete, the labelled count."""
    cover = Cover(shape)
    masks = cover.unique(limit=limit)
    complete = limit is None or len(masks) < limit
    order = len(cover.symmetries)
    labelled = sum(order // cover.stabiliser_size(m) for m in masks)
    return SolveResult(shape, order, tuple(cover.solution(m) for m in masks), labelled, complete)


def layers_text(shape: Shape, solution: Solution) -> str:
    """The cover as letter layers, bottom first, north row first."""
    grid = solution.grid()
    nx, ny, nz = shape.extent
    blocks = []
    for z in range(nz):
        rows = []
        for y in reversed(range(ny)):
            rows.append("".join(BY_NAME[grid[(x, y, z)]].letter if (x, y, z) in grid else "." for x in range(nx)))
        blocks.append(f"z={z}:  " + "\n      ".join(rows))
    return "\n".join(blocks)


LEGEND = "  ".join(f"{p.letter}={p.part} {p.name}" for p in PIECES)
