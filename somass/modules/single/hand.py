"""Finding the hand in the picture: its marker, its fingertips, and find-hand (thesis §4.5, §4.6, appendix A).

The hand is black with white fingertips and a brightly coloured marker
(§4.3).  ``find-hand`` closes and opens the fingers and takes a picture each
time: only the fingers change between the two, so their difference shows
where the fingertips are without knowing anything of the camera (§4.6).
"""
from __future__ import annotations

import numpy as np

from somass.modules.single.design import FAMILY, MARKER
from somass.modules.single.pictures import rig
from somass.modules.single.views import Tips, white
from somass.registry import ModuleFailure, behaviour, param
from somass.vision.blobs import find_blobs
from somass.vision.fingertips import find_tip
from somass.vision.marker import find_hand_marker as marker_blob
from somass.vision.motion import changed
from somass.vision.pipeline import grey
from somass.vision.threshold import otsu

MARKER_MIN_AREA = 6     #: pixels: a smaller patch of the marker's colour is noise, not the marker
MIN_TIP_AREA = 6        #: pixels: a smaller white blob is not a fingertip one can track (§4.7)
MIN_TIP_SPAN = 30.0     #: pixels between the fingertips below which they are "too small in the image" (§4.7)
CHANGE_LEVEL = 30       #: grey levels of difference that count as the fingers having moved there (§4.6)
CHANGE_OPEN = 1         #: no opening of the changed mask: a far fingertip is only a few pixels
BLOB_MIN_AREA = 2       #: pixels: the smallest bright changed blob taken for a fingertip candidate
#: The window find-tip searches around a candidate blob: this many times its bounding box, centred on it,
#: so that the whole white tip is inside even when the difference showed only part of it.
TIP_WINDOW = 3


@behaviour(
    "find-hand-marker",
    objective="Locate the brightly coloured marker on the hand in a colour picture (its centroid).",
    params=(),
    assumptions=("the marker is in view and is the only saturated patch of its colour",),
    failures=("no hand marker in view",),
    requires=("camera-sees-hand",),
    knows=("threshold: the marker's colour (green) and blob size",), senses=("camera",), coupling="perception",
    section="§4.5, §7.3, appendix A", family=FAMILY, level="ground",
    returns="(x, y) image centroid of the marker",
)
def find_hand_marker(ctx) -> np.ndarray:
    _, _, _, cam = rig(ctx)
    blob = marker_blob(cam.grab(colour=True), MARKER, min_area=MARKER_MIN_AREA)
    if blob is None:
        raise ModuleFailure("find-hand-marker", "no hand marker in view")
    return np.asarray(blob.centroid)


def _around(blob, grey_image):
    """find-tip in a window TIP_WINDOW times *blob*'s box, centred on it; the blob itself if nothing is there."""
    x, y, bw, bh = blob.bbox
    pad = (TIP_WINDOW - 1) // 2
    t = find_tip(grey_image, (x - pad * bw, y - pad * bh, TIP_WINDOW * bw, TIP_WINDOW * bh),
                 min_area=BLOB_MIN_AREA, min_level=0)
    return t if t is not None else blob


@behaviour(
    "find-fingertips",
    objective="Locate the left and right fingertips: in two windows made from the difference picture, "
              "the lowest white blobs.",
    params=(param("w", "value", doc="the difference picture of find-hand (fingers closed vs open)"),
            param("image", "value", doc="the picture with the fingers open")),
    assumptions=("only the fingers changed between the two pictures", "the fingertips are white"),
    failures=("fewer than two fingertips found", "the fingertips are too small in the image"),
    knows=("size: the fingertips' white blobs",), senses=(), coupling="perception",
    section="§4.6, appendix A", family=FAMILY, level="ground",
    returns="Tips (left, right blobs)",
)
def find_fingertips(ctx, w, image) -> Tips:
    g = grey(image)
    moved = changed(w, CHANGE_LEVEL, CHANGE_OPEN)
    vals = g[moved > 0]
    if vals.size < 2 * MIN_TIP_AREA:
        raise ModuleFailure("find-fingertips", "the fingers did not show moving (nothing changed between the pictures)")
    level = otsu(np.bincount(vals, minlength=256))       # the tips against the dark fingers and cloth
    bright = (moved > 0) & (g > level)
    blobs = [b for b in find_blobs(bright.astype(np.uint8), g) if b.area >= BLOB_MIN_AREA]
    if len(blobs) < 2:
        raise ModuleFailure("find-fingertips", f"found {len(blobs)} fingertip(s), expected 2")
    two = sorted(blobs[:2], key=lambda b: b.centroid[0])
    out = Tips(*(_around(b, g) for b in two))
    if min(out.left.area, out.right.area) < MIN_TIP_AREA or out.span < MIN_TIP_SPAN:
        raise ModuleFailure("find-fingertips", f"the fingertips are too small in the image "
                                               f"({out.span:.0f} px apart, {min(out.left.area, out.right.area)} px): "
                                               "a wide-angle lens or a camera too far away (§4.7)")
    return out


#: What find-hand uses, and find-part too (it repeats find-hand to keep the two pictures).
HAND_PICTURE_USES = ("find-fingertips", "subtract-pictures", "take-picture")


@behaviour(
    "find-hand",
    objective="Locate the hand by the difference of two pictures, fingers closed and fingers open.",
    params=(),
    assumptions=("the hand is empty and still, in view", "nothing else moves meanwhile"),
    uses=HAND_PICTURE_USES,
    failures=("fewer than two fingertips found", "the fingertips are too small in the image"),
    requires=("hand-empty", "camera-sees-hand"),
    knows=("size: the fingertips' blobs",), senses=("camera",), coupling="sense-once",
    section="§4.6, §7.3, appendix A", family=FAMILY, level="ground",
    returns="Tips, with the fingers open",
)
def find_hand(ctx) -> Tips:
    return hand_pictures(ctx)[0]


def hand_pictures(ctx) -> tuple[Tips, np.ndarray, np.ndarray]:
    """find-hand, keeping its two pictures (grey, fingers closed and open) for find-part."""
    hand, gripper, _, _ = rig(ctx)
    hand.wait()
    gripper.close()
    gripper.wait()
    closed = ctx.call("take-picture", None, True)
    gripper.open()
    gripper.wait()
    opened = ctx.call("take-picture", None, True)
    wo = white(opened)
    tips = ctx.call("find-fingertips", ctx.call("subtract-pictures", white(closed), wo), wo)
    return tips, grey(closed), grey(opened)
