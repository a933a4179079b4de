"""Pictures of a cell at the start of a run, for people (``somass render``; docs/architecture.md §6).

What a module's camera sees (``camera``, ``left``, ``right``) after its first
frame period, or the fixed observer's view of the whole cell (``overview``),
which no module ever gets.  Writing is atomic: a PNG is encoded in memory and
renamed into place, so a failure never leaves a half-written file.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import cv2
import numpy as np

CAMERAS = ("camera", "left", "right", "overview")


def start_frame(cell=None, seed: int = 0, camera: str = "camera", colour: bool = True) -> np.ndarray:
    """The first frame camera *camera* grabs in the cell *cell* (a path or None for the default) with *seed*.

    *camera* is a camera of the cell by name (``eye``, ``left`` …), ``camera``
    for the cell's primary camera, or ``overview``.  Raises
    ``sim.cellfile.CellError`` (located at the bad field) for a bad cell file,
    ``ValueError`` for a camera the cell lacks.
    """
    from sim.cell import build

    c = build(cell, seed)
    if camera == "overview":
        grabber = c.rig.overview
    elif camera in c.rig.cameras:
        grabber = c.rig.cameras[camera]
    else:
        grabber = getattr(c.rig, camera, None) if camera in CAMERAS else None
    if grabber is None:
        have = ', '.join(c.rig.cameras) or 'none'
        what = "primary camera" if camera == "camera" else f"camera {camera!r}"
        raise ValueError(f"the cell {c.spec.name!r} has no {what} (it has: {have})")
    return grabber.grab(colour=colour)


def write_png(path: str | Path, image: np.ndarray) -> None:
    """Write *image* as a PNG at *path*, all or nothing."""
    p = Path(path)
    ok, data = cv2.imencode(".png", image)
    if not ok:
        raise OSError(f"{p}: could not encode the image as PNG")
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=str(p.parent if str(p.parent) else "."))
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data.tobytes())
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
