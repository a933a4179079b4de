"""Drawing what the visual routines saw, and reading and writing image files for ``somass vision`` (§8, figure 8-9).

Figure 8-9 shows the corner filter's result on a typical image; this draws
the same kind of picture: each object's boundary, its corner-to-corner edges,
its corners and its centroid, over the frame, with the threshold and the
window.  File errors come back as :class:`ImageFileError` with a message
naming the file, for the command line to print.
"""
from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from somass.vision.pipeline import Scene

_PALETTE = [(0, 200, 255), (255, 160, 0), (80, 220, 80), (255, 80, 200), (200, 200, 0), (120, 120, 255)]
_WRITABLE = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".pgm"}


class ImageFileError(Exception):
    """An image file that cannot be read or written; the message names the file."""


def read_image(path: str) -> np.ndarray:
    """Read an image file as 8-bit BGR or grey (alpha dropped), or raise :class:`ImageFileError`."""
    p = Path(path)
    if not p.exists():
        raise ImageFileError(f"{path}: error: no such file")
    if p.is_dir():
        raise ImageFileError(f"{path}: error: is a directory, not an image")
    try:
        data = np.fromfile(str(p), dtype=np.uint8)
    except OSError as exc:
        raise ImageFileError(f"{path}: error: cannot read: {exc.strerror}") from None
    img = cv2.imdecode(data, cv2.IMREAD_UNCHANGED) if data.size else None
    if img is None:
        raise ImageFileError(f"{path}: error: not an image file OpenCV can read")
    if img.dtype == np.uint16:
        img = (img >> 8).astype(np.uint8)
    elif img.dtype != np.uint8:
        raise ImageFileError(f"{path}: error: {img.dtype} images are not supported; use 8- or 16-bit")
    if img.ndim == 3 and img.shape[2] == 4:
        img = cv2.cvtColor(img, cv2.COLOR_BGRA2BGR)
    elif img.ndim == 3 and img.shape[2] == 1:
        img = img[:, :, 0]
    return img


def check_output(path: str) -> None:
    """Raise :class:`ImageFileError` unless *path* can be written as an image (before any work is done)."""
    p = Path(path)
    if p.suffix.lower() not in _WRITABLE:
        raise ImageFileError(f"{path}: error: the output must end in one of {', '.join(sorted(_WRITABLE))}")
    if not p.resolve().parent.is_dir():
        raise ImageFileError(f"{path}: error: no such directory")
    if p.is_dir():
        raise ImageFileError(f"{path}: error: is a directory")


def write_image(path: str, image: np.ndarray) -> None:
    """Write atomically: encode, write a temporary file beside *path*, then rename over it."""
    check_output(path)
    p = Path(path)
    ok, buf = cv2.imencode(p.suffix.lower(), image)
    if not ok:
        raise ImageFileError(f"{path}: error: OpenCV cannot encode {p.suffix} images")
    from somass.atomic import OutputError, write_bytes

    try:
        write_bytes(p, buf.tobytes())
    except OutputError as exc:
        raise ImageFileError(str(exc)) from None


def draw(image: np.ndarray, scene: Scene) -> np.ndarray:
    """A BGR copy of *image* with every object's boundary, edges, corners and centroid drawn."""
    out = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR) if image.ndim == 2 else image.copy()
    scale = max(1, round(max(out.shape[:2]) / 400))
    if scene.window is not None:
        x, y, w, h = scene.window
        cv2.rectangle(out, (x, y), (x + w - 1, y + h - 1), (255, 255, 255), 1)
    for i, o in enumerate(scene.objects):
        col = _PALETTE[i % len(_PALETTE)]
        b = o.boundary
        out[b[:, 1], b[:, 0]] = col
        for e in o.edges:
            cv2.line(out, e.start, e.end, (0, 0, 255), scale, cv2.LINE_AA)
        for cx, cy in o.corners:
            cv2.circle(out, (int(cx), int(cy)), 2 * scale + 1, (0, 255, 255), scale, cv2.LINE_AA)
        c = (int(round(o.centroid[0])), int(round(o.centroid[1])))
        cv2.drawMarker(out, c, col, cv2.MARKER_CROSS, 6 * scale, scale)
        cv2.putText(out, str(i), (c[0] + 4, c[1] - 4), cv2.FONT_HERSHEY_SIMPLEX, 0.4 * scale, col, 1, cv2.LINE_AA)
    cv2.putText(out, f"T={scene.threshold} ({scene.method}) objects={len(scene.objects)}", (4, 12 * scale),
                cv2.FONT_HERSHEY_SIMPLEX, 0.4 * scale, (255, 255, 255), 1, cv2.LINE_AA)
    return out


def summary(scene: Scene) -> str:
    """A short human-readable report of a scene (the non-JSON output of ``somass vision``)."""
    lines = [f"threshold {scene.threshold} ({scene.method}), {len(scene.objects)} object(s)"
             + (f" in window {scene.window}" if scene.window else "")]
    for i, o in enumerate(scene.objects):
        a = o.attributes
        lines.append(f"  [{i}] centroid ({a.centroid[0]:.1f}, {a.centroid[1]:.1f})  area {a.area:.0f}  "
                     f"perimeter {a.perimeter}  orientation {a.orientation_deg:.1f}°  "
                     f"eccentricity {a.eccentricity:.2f}  corners {len(o.corner_index)}  edges {len(o.edges)}")
        if len(o.corner_index):
            lines.append("      corners " + " ".join(f"({int(x)},{int(y)})" for x, y in o.corners))
    return "\n".join(lines)
