"""The visual routines that are *ground* modules in the thesis, registered with their specifications (§7.7, figure 7-4).

"Almost all ground modules belong to one of two groups: visual routines and
robot motion routines" (§7.7).  Figure 7-4 lists the visual ones.  Those
registered here are the picture-level routines; they take and return images
and vision values (``Kind.VALUE``), so they are called by other modules,
never from a plan.  Each is a thin wrapper over a plain function of
:mod:`somass.vision`, which stays a pure image library: it registers nothing
and knows no device.

``find-hand-marker``, ``find-fingertips`` and ``camera-track-tips`` are also
ground visual routines in figure 7-4, but they drive the camera through the
single-camera family; their specifications are registered there
(``somass.modules.single.hand`` and ``.tracking``), on :mod:`somass.vision.marker` and
:mod:`somass.vision.fingertips`.
"""
from __future__ import annotations

import numpy as np

from somass.devices import MissingDevice
from somass.registry import ModuleFailure, behaviour, param
from somass.vision.motion import find_moving as _find_moving
from somass.vision.motion import subtract_pictures as _subtract
from somass.vision.pipeline import Outline, Scene, analyse

_FAMILY = "vision"
_IMAGE = "an 8-bit frame (grey H×W or BGR H×W×3), x right, y down"
_WINDOW = "optional (x, y, w, h) region of interest; None for the whole frame"


MOTION_LEVEL = 30       #: grey levels of difference that count as motion (somass.vision.motion's default)
MOTION_MIN_AREA = 20    #: pixels: the smallest moving blob (somass.vision.motion's default)
VERTICAL_TOL = 20.0     #: degrees from the image vertical that get-vertical-edges accepts by default (§7.5)
CLOSING = 3             #: pixels: get-blocks closes the binary picture so the wood's dark grain does not notch it


def _camera(ctx, module: str):
    try:
        return ctx.camera()
    except MissingDevice as exc:
        raise ModuleFailure(module, f"the cell has no camera ({exc})") from None


@behaviour(
    "take-picture",
    objective="Grab a frame (or a window of one, which is cheaper) from the cell's camera.",
    params=(param("window", "value", doc=_WINDOW), param("colour", "value", doc="True for a BGR frame (the marker needs colour)")),
    assumptions=("the cell has a camera",),
    failures=("the cell has no camera",),
    senses=("camera",), coupling="perception",
    section="§8.1, §8.7, figure 7-4", family=_FAMILY, level="ground",
    returns="the picture: uint8 H×W (grey) or H×W×3 (BGR)",
)
def take_picture(ctx, window=None, colour=False) -> np.ndarray:
    """Grab a picture; grabbing advances the cell's clock by the camera's period (docs/architecture.md §5)."""
    return _camera(ctx, "take-picture").grab(window, colour=bool(colour))


@behaviour(
    "subtract-pictures",
    objective="The absolute difference of two pictures of the same size: what changed between them.",
    params=(param("a", "value", doc=_IMAGE), param("b", "value", doc=_IMAGE)),
    assumptions=("both pictures come from the same camera, unmoved, with the same size",),
    failures=("the pictures differ in size",),
    senses=(), coupling="perception",
    section="§4.6, figure 7-4", family=_FAMILY, level="ground",
    returns="uint8 H×W |a − b|",
)
def subtract_pictures(ctx, a, b) -> np.ndarray:
    try:
        return _subtract(a, b)
    except ValueError as exc:
        raise ModuleFailure("subtract-pictures", str(exc).split(": ", 1)[-1]) from None


@behaviour(
    "find-moving",
    objective="Locate what moved between two successive pictures (the moving hand, for head-follow).",
    params=(param("a", "value", doc=_IMAGE), param("b", "value", doc=_IMAGE), param("window", "value", doc=_WINDOW),
            param("level", "value", doc="grey levels of difference that count as motion (default 30)"),
            param("min_area", "value", doc="pixels: the smallest moving blob (default 20)")),
    assumptions=("nothing moves in view except the hand", "the camera did not move between the pictures"),
    failures=("the pictures differ in size",),
    knows=("threshold: 30 grey levels of difference, blobs of 20 pixels",), senses=(), coupling="perception",
    section="§4.5, §7.3", family=_FAMILY, level="ground",
    returns="a somass.vision.motion.Motion (centroid, area, bbox, blobs), or None if nothing moved",
)
def find_moving(ctx, a, b, window=None, level=MOTION_LEVEL, min_area=MOTION_MIN_AREA):
    """The difference of the two pictures is taken by :func:`somass.vision.motion.find_moving` itself."""
    try:
        return _find_moving(a, b, level=level, min_area=min_area, window=window)
    except ValueError as exc:
        raise ModuleFailure("find-moving", str(exc).split(": ", 1)[-1]) from None


@behaviour(
    "get-blocks",
    objective="Segment a picture by the thesis's threshold, trace every object and give its attributes, corners and edges.",
    params=(param("image", "value", doc=_IMAGE), param("window", "value", doc=_WINDOW)),
    assumptions=("the parts are brighter than the black cloth", "the background is the highest peak of the histogram"),
    failures=("the window does not overlap the picture",),
    knows=("threshold: the thesis's histogram threshold (§8.2)",), senses=(), coupling="perception",
    section="§8.2–§8.5, figure 7-4", family=_FAMILY, level="ground",
    returns="a somass.vision.pipeline.Scene: threshold and objects (Outline), largest first",
)
def get_blocks(ctx, image, window=None) -> Scene:
    """The chapter-8 pipeline, with a 3×3 closing so the wood's dark grain does not notch the outlines."""
    try:
        return analyse(image, window=window, close=CLOSING)
    except ValueError as exc:
        raise ModuleFailure("get-blocks", str(exc)) from None


def _largest(ctx, module: str, image, window, n: int) -> tuple[Outline, ...]:
    scene = ctx.call("get-blocks", image, window)
    if len(scene.objects) < n:
        raise ModuleFailure(module, f"saw {len(scene.objects)} object(s), expected {n}")
    return scene.objects[:n]


@behaviour(
    "get-two-blocks",
    objective="The two largest objects in the picture (the block in the hand and the block on the table).",
    params=(param("image", "value", doc=_IMAGE), param("window", "value", doc=_WINDOW)),
    assumptions=("two blocks are in view and do not overlap in the picture",),
    uses=("get-blocks",),
    failures=("fewer than two objects seen",),
    senses=(), coupling="perception",
    section="§7.5, figure 7-4", family=_FAMILY, level="ground",
    returns="a tuple of two Outline, larger first",
)
def get_two_blocks(ctx, image, window=None):
    return _largest(ctx, "get-two-blocks", image, window, 2)


@behaviour(
    "get-three-blocks",
    objective="The three largest objects in the picture (the blocks stack-blocks will stack).",
    params=(param("image", "value", doc=_IMAGE), param("window", "value", doc=_WINDOW)),
    assumptions=("three blocks are in view and do not overlap in the picture",),
    uses=("get-blocks",),
    failures=("fewer than three objects seen",),
    senses=(), coupling="perception",
    section="§7.4, figure 7-4", family=_FAMILY, level="ground",
    returns="a tuple of three Outline, largest first",
)
def get_three_blocks(ctx, image, window=None):
    return _largest(ctx, "get-three-blocks", image, window, 3)


def vertical_edges(objects, tolerance_deg: float = VERTICAL_TOL):
    """Edges of *objects* within *tolerance_deg* of the image vertical, longest first (§7.5)."""
    out = []
    for o in objects:
        for e in o.edges:
            a = abs(e.angle_deg) % 180.0
            if abs(a - 90.0) <= tolerance_deg:
                out.append(e)
    out.sort(key=lambda e: -e.length)
    return out


@behaviour(
    "get-vertical-edges",
    objective="The near-vertical edges of the objects in a picture (hand-move-above-precise aligns on them).",
    params=(param("image", "value", doc=_IMAGE + ", or a Scene / Outlines already found"),
            param("tolerance", "value", doc="degrees from the image vertical (default 20)")),
    assumptions=("the camera is nearly level, so vertical edges of the blocks look vertical",),
    uses=("get-blocks",),
    failures=("no vertical edge seen",),
    knows=("threshold: 20° from the image vertical",), senses=(), coupling="perception",
    section="§7.5, figure 7-4", family=_FAMILY, level="ground",
    returns="a list of somass.vision.corners.Edge, longest first",
)
def get_vertical_edges(ctx, image, tolerance=VERTICAL_TOL):
    if isinstance(image, Scene):
        objects = image.objects
    elif isinstance(image, (tuple, list)):
        objects = image
    else:
        objects = ctx.call("get-blocks", image).objects
    edges = vertical_edges(objects, float(tolerance))
    if not edges:
        raise ModuleFailure("get-vertical-edges", "no vertical edge seen")
    return edges
