"""Preparing a run: everything that can be wrong with the input, found before anything moves (thesis §4.1.3).

:func:`prepare` resolves the plan, the cell and the figure (a path, or a
bundled name: :mod:`somass.data`), checks the plan against the cell's names
and the registry, reads its ``; somass-target:`` header, chooses the yaw
reading (:mod:`somass.lang.vplus`) and validates the options.  It returns a
frozen :class:`PreparedRun`, or raises :class:`~somass.run.errors.RunError`
with the message to print.  It never prints and never touches the simulator.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from somass.lang import ast
from somass.run.errors import RunError
from somass.run.options import check_disturbance


@dataclass(frozen=True)
class PreparedRun:
    """A checked plan, ready to run on a cell built for ``seed``.

    ``cell_label`` is how the progress header names the cell (the user's
    ``--cell`` as given, or ``default``); ``cell_path`` is the file itself.
    ``shape_cells`` is the figure to score against when one was given
    (``--shape``, or the bundled plan's index entry when it has no header).
    """

    plan_path: Path
    program: ast.Program             #: read with the chosen yaw reading
    source_lines: tuple[str, ...]
    cell_path: Path
    cell_label: str
    seed: int
    header: dict | None
    shape_cells: tuple | None
    yaw_reading: str                 #: "right" or "vplus"
    disturbance: tuple[float, float] | None
    trace_path: Path | None = None
    frames_dir: str | None = None
    video_path: str | None = None
    fps: float = 5.0


def _resolve(kind: str, name: str) -> Path:
    from somass.data import DataError, resolve

    try:
        return resolve(kind, name)
    except DataError as exc:
        raise RunError(str(exc)) from None


def _check(path: Path, cell_path: Path) -> tuple[ast.Program, list[str], str]:
    from somass.lang.cellnames import load_cell_names
    from somass.lang.check import check_program
    from somass.lang.errors import PlanError
    from somass.lang.parser import parse, split_lines
    from somass.lang.source import read_plan
    from somass.registry import FamilyImportError, default_registry

    try:
        names = load_cell_names(cell_path)
        text = read_plan(path)
        program = parse(text, str(path))
        lines = split_lines(text)
        diags = check_program(program, lines, default_registry(), names)
    except PlanError as e:
        raise RunError(str(e)) from None
    except FamilyImportError as e:     # a module family that fails to import is named, never a traceback
        raise RunError(str(e)) from None
    if diags:
        raise RunError("\n".join(d.format() for d in diags))
    return program, lines, text


def _header(text: str, path: Path) -> dict | None:
    from somass.lang.target import HeaderError, read_target_header

    try:
        header, _ = read_target_header(text, str(path))
    except HeaderError as exc:
        raise RunError(str(exc)) from None
    return header


def _shape_cells(shape: str) -> tuple:
    from somass.planner.shape import ShapeError, load_shape

    try:
        return tuple(load_shape(_resolve("shape", shape)).cells)
    except ShapeError as exc:
        raise RunError(str(exc)) from None


def prepare(plan: str, *, cell: str | None = None, seed: int = 0, shape: str | None = None,
            yaw: str = "auto", disturbance: tuple[Any, Any] | None = None, trace: str | None = None,
            frames: str | None = None, video: str | None = None, fps: float = 5.0) -> PreparedRun:
    """Resolve and check everything a run needs; raises :class:`RunError` for bad input.

    *plan*, *cell* and *shape* are paths or bundled names.  With no *cell*,
    the bundled plan's index entry names it, else the default cell.  The
    target is *shape* if given, else the plan's header, else the bundled
    plan's index entry.  *disturbance* ``(± mm, ± degrees)`` overrides the
    cell's ``[disturbance]`` ranges.
    """
    from somass.atomic import OutputError, check_directory, check_parent
    from somass.data import DataError, cell_or_default, plan_entry
    from somass.lang.vplus import read_yaws, yaw_reading

    path = _resolve("plan", plan)
    entry = plan_entry(path)
    try:
        cell_path = cell_or_default(cell if cell is not None else entry.cell)
    except DataError as exc:
        raise RunError(str(exc)) from None
    program, lines, text = _check(path, cell_path)
    header = _header(text, path)
    shape_cells = None
    if shape:
        shape_cells = _shape_cells(shape)
    elif header is None and entry.shape is not None:
        shape_cells = _shape_cells(entry.shape)
    trace_path = None
    try:
        if trace:
            trace_path = check_parent(trace)
        if frames:
            check_directory(frames)
        if video:
            if Path(video).suffix.lower() != ".mp4":
                raise RunError(f"{video}: error: the video must be an .mp4 file")
            check_parent(video)
    except OutputError as exc:
        raise RunError(str(exc)) from None
    try:
        reading = yaw_reading(yaw, header is not None)
    except ValueError as exc:
        raise RunError(f"--yaw {yaw}: error: {exc}") from None
    if disturbance is not None:
        disturbance = check_disturbance(*disturbance)
    return PreparedRun(plan_path=path, program=read_yaws(program, reading), source_lines=tuple(lines),
                       cell_path=cell_path, cell_label=cell or entry.cell or "default", seed=seed, header=header,
                       shape_cells=shape_cells, yaw_reading=reading, disturbance=disturbance,
                       trace_path=trace_path, frames_dir=frames, video_path=video, fps=fps)
