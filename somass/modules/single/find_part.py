"""find-part: the part below the hand and its top edge, in the picture (thesis §4.3, §4.6, §4.8, §7.3, appendix A).

The module repeats find-hand's two pictures (fingers closed and open) itself,
because it needs them: their combination is the view below the hand with
neither finger hiding the part (:func:`~.views.without_fingers`).  It then
thresholds a window where the part's top should be, takes the object nearest
that place, its top corner, and the edge there most parallel to the
fingertips.  It segments with the chapter-8 pipeline directly, with a corner
filter scaled to the cube, rather than through ``get-blocks`` (whose fixed
filter and closing suit the stereo blocks of chapter 7).

Every size below is in cube sizes or mm at the hand, turned into pixels by
the fingertip span's image (``s``, px per mm): nothing depends on where the
camera is.  The sizes were set on the default and reach cells' chair and
plan56 runs while ``reach`` was built (commits db07de9, e92c294, 8e0000d,
b18bd1f, 8ed5a3c, 72fb63d; ``docs/reach.md``), not fitted by a search.
"""
from __future__ import annotations

import math

import numpy as np

from somass.modules.single import servo as sv
from somass.modules.single.design import FAMILY, H, MARKER_HEIGHT
from somass.modules.single.hand import HAND_PICTURE_USES, hand_pictures
from somass.modules.single.pictures import rig, size
from somass.modules.single.views import ImageEdge, PartView, top_edges, without_fingers
from somass.registry import ModuleFailure, behaviour
from somass.vision.pipeline import analyse

TRIES = 3               #: find-part looks this many times (a new pair of pictures each) before it fails
#: The search window round the expected top, in mm at the hand: this far either side of it, ...
HALF_WIDTH = 90
ABOVE = 50              #: ... this far above it (a part lying a little behind) ...
ABOVE_TIPS = 20         #: ... but from at least this far above the fingertips (a steep view puts the part up there)
RAISE = 80              #: mm higher still, once, when every object in the window was cut by its top
BELOW = 170             #: ... and this far below it (a part lying in front, nearer the camera; and a long part)
MIN_WINDOW = 8          #: pixels: a window narrower or shorter than this is outside the picture
CLOTH_PERCENTILE = 50   #: the window's median is the black cloth (the part covers less than half of it) ...
PART_PERCENTILE = 99    #: ... and its 99th percentile the part's brightest wood
MIN_CONTRAST = 25       #: grey levels between the cloth and the part below which thresholding fails (§4.7)
WORM_PER_CUBE = 3.0     #: the corner filter's worm is a third of the cube's image (§8.5's w, scaled) ...
WORM_MIN, WORM_MAX = 3, 10  #: ... within these pixels (the thesis's fixed worm suits one image scale only)
WORM_ARC = 0.7          #: the corner filter's arc threshold a as a share of w (§8.5)
MIN_SIDE = 0.3          #: cubes: an object smaller than this square is noise or a fingertip
MIN_CORNERS = 3         #: an outline with fewer corners is not a part's silhouette
CORNER_TRIES = 3        #: the top corner, then the next ones down, for a good edge
CUT_MARGIN = 1          #: pixels: an outline this close to the window's top was cut by it
MIN_EDGE = 0.35         #: cubes: the shortest top edge taken (a spurious corner makes a shorter one)
EDGE_FIT = 0.6          #: cubes of boundary fitted next to the corner to re-aim an edge with a step in it
MAX_EDGE = 2.6          #: cubes: the longest top edge taken (the ell's three cubes seen obliquely)
#: degrees: the largest angle between the edge and the fingertip line in the image; so wide because
#: hand-approach chooses again through T (the ±40° extension, figure 4-15; commit b18bd1f).
MAX_TILT = 80.0
#: mm: reach's assumption, the part lies within ±30 mm of p in x and y (§4.7, §4.8) ...
DISTURBANCE = 30.0
#: ... and the camera is at least this far from the work (§4.7's 50-150 cm); together with the cube they
#: bound how far below ``expect`` (nearer the camera) the part's top corner can lie in the picture.
NEAREST_CAMERA = 500.0


@behaviour(
    "find-part",
    objective="Look for a part underneath the hand and return its top edge: find the hand, threshold a window "
              "below it, take the object nearest the hand, its top corner and the edge there most parallel "
              "to the fingertips; up to 3 tries.",
    params=(),
    assumptions=("the camera aims at the part (head-look-down)", "the part is near the hand and does not overlap "
                 "other parts in the picture", "the part stands out from the dark table"),
    uses=HAND_PICTURE_USES + ("find-hand-marker",),
    failures=("no good edge below the hand in 3 tries", "low contrast: the part does not stand out from the table"),
    requires=("hand-empty", "hand-above(part)", "camera-aimed-at(part)"),
    knows=("size: the window below the hand, from the fingertips' span", "threshold: 3 tries for a good edge"),
    senses=("camera",), coupling="sense-once",
    section="§4.3, §4.6, §4.8, §7.3, appendix A", family=FAMILY, level="ground",
    returns="PartView (top corner, the chosen edge and the other edge at the corner)",
)
def find_part(ctx) -> PartView:
    _, gripper, _, cam = rig(ctx)
    W, Hh = size(cam)
    cube = ctx.cube
    why = "nothing below the hand"
    for _attempt in range(TRIES):
        tips, closed, opened = hand_pictures(ctx)
        s = tips.span / (gripper.width + ctx.hand_shape.finger_thickness)      # px per mm at the hand
        mid = tips.mid
        # Where the top should be: 2h below the fingertips.  The marker is MARKER_HEIGHT above them, so
        # the image of "down" is known before the hand has moved; a part lying further off (behind, in
        # the picture higher up) is told apart by that.
        up = ctx.call("find-hand-marker") - mid
        expect = mid - up * (2 * H / MARKER_HEIGHT)
        win = _search_window(expect, mid, s, (W, Hh))
        if win is None:
            why = "the view below the hand is outside the picture"
            continue
        x0, y0, x1, y1 = win[0], win[1], win[0] + win[2], win[1] + win[3]
        g = without_fingers(tips, closed, opened)
        sub = g[y0:y1, x0:x1]
        lo, hi = np.percentile(sub, (CLOTH_PERCENTILE, PART_PERCENTILE))
        if hi - lo < MIN_CONTRAST:
            raise ModuleFailure("find-part", f"low contrast: the part does not stand out from the table "
                                             f"({hi - lo:.0f} grey levels)")
        w = int(min(WORM_MAX, max(WORM_MIN, round(cube * s / WORM_PER_CUBE))))   # the corner filter's worm (§8.5)
        scene = analyse(g, window=win, min_area=(MIN_SIDE * cube * s) ** 2, w=w, a=WORM_ARC * w)
        lowest = expect[1] + _lowest_top(cube, s)
        best, best_i, cut, far = _nearest_top(scene.objects, y0, expect, lowest)
        if best is None and cut and y0 > 0:
            # every object was cut by the window's top: a long part lying away from the camera (the ell or
            # the zed seen end-on from a steep view, default seeds 2 and 17) reaches up past the fingertips
            # in the picture.  Look higher, once: its outline then ends at the picture's top or at the hand.
            # So also when the only whole outlines lie lower than the part can (another part, nearer the
            # camera) and the part's own, by the fingertips, just touched the window's top (default seeds 2
            # and 300's ell, from 50° down).
            win = _search_window(expect, mid, s, (W, Hh), ABOVE_TIPS + RAISE)
            if win is not None:
                y0 = win[1]
                scene = analyse(g, window=win, min_area=(MIN_SIDE * cube * s) ** 2, w=w, a=WORM_ARC * w)
                best, best_i, cut, far = _nearest_top(scene.objects, y0, expect, lowest)
        if best is None:
            why = "no object below the hand" + (" (every object was cut by the window's top)" if cut else "")
            if far is not None:
                why = (f"the nearest whole object's top lies {(far - expect[1]) / s:.0f} mm nearer the camera "
                       f"than the part can (at most {(lowest - expect[1]) / s:.0f} mm)")
            continue
        u = tips.vector
        def tilt(e: ImageEdge) -> float:
            return abs(sv.line_angle(u, e.vector))
        def good(e: ImageEdge) -> bool:
            return MIN_EDGE * cube * s <= e.length <= MAX_EDGE * cube * s and tilt(e) <= MAX_TILT
        # the top corner first; if its edges are no good (a sliver of another part, or a spike where the
        # hand cuts the outline: default seed 17's zed from nearly overhead), the next corners down.  The
        # edge most parallel to the fingertips first, at each corner; only if no corner has a good one, the
        # most parallel of the other edges at them: a step in the far boundary cuts the most parallel edge
        # short (the zed's lower far cube, its far edge nearly level with the top's in the picture from 42°
        # down: default seed 7's b6, 6 and 8 px edges either side of a 3 px notch, the next 16 px).
        order = [best_i] + [int(j) for j in np.argsort(best.corners[:, 1], kind="stable") if int(j) != best_i]
        found, others = None, []
        for i in order[:CORNER_TRIES]:
            pair = top_edges(best, i, MIN_EDGE * cube * s, EDGE_FIT * cube * s)
            if pair is None:
                why = "the object below the hand has no corners"
                continue
            a, b = sorted(pair, key=tilt)
            if not good(a):
                why = f"no good edge (length {a.length:.0f} px, {tilt(a):.0f}° from the fingertips)"
                if good(b):
                    others.append((tilt(b), i, b, a))
                continue
            found = (i, a, b)
            break
        if found is None and others:
            _, i, a, b = min(others, key=lambda t: t[0])
            found = (i, a, b)
        if found is None:
            continue
        i, a, b = found
        good_b = MIN_EDGE * cube * s <= b.length <= MAX_EDGE * cube * s
        return PartView(tuple(best.corners[i].astype(float)), a, b if good_b else None, tips, scene.threshold)
    raise ModuleFailure("find-part", f"no good edge below the hand in {TRIES} tries ({why})")


def _search_window(expect: np.ndarray, mid: np.ndarray, s: float, frame: tuple[int, int],
                   above_tips: float = ABOVE_TIPS):
    """The (x, y, w, h) window round the expected top, clipped to the frame; None if too little is left.

    A steep view puts the part up by the fingertips, so the window reaches at least *above_tips* mm above them.
    """
    x0 = int(max(0, expect[0] - HALF_WIDTH * s))
    x1 = int(min(frame[0], expect[0] + HALF_WIDTH * s))
    y0 = int(max(0, min(expect[1] - ABOVE * s, mid[1] - above_tips * s)))
    y1 = int(min(frame[1], expect[1] + BELOW * s))
    if x1 - x0 < MIN_WINDOW or y1 - y0 < MIN_WINDOW:
        return None
    return (x0, y0, x1 - x0, y1 - y0)


def _lowest_top(cube: float, s: float) -> float:
    """Pixels: how far below ``expect`` the part's top corner can lie in the picture, at most.

    The grasped cube is the part's top one and the disturbance turns the part about it, so its top face's
    centre lies within ``DISTURBANCE``·√2 of p and its corners another half diagonal out; the outline's top
    corner is no lower in the picture than the highest of them.  A horizontal offset of L mm moves a point
    at most L·s' pixels, s' the scale at the part: that is nearer the camera than the fingertips by at most
    the hand's height above the top (2H) and the offset, so s' ≤ s·NEAREST/(NEAREST − depth).
    """
    reach = DISTURBANCE * math.sqrt(2.0) + cube / math.sqrt(2.0)
    depth = math.hypot(2 * H, reach)
    return reach * s * NEAREST_CAMERA / (NEAREST_CAMERA - depth)


def _nearest_top(objects, y0: int, expect: np.ndarray, lowest: float = math.inf):
    """(outline, index of its top corner, whether an outline was cut, the top's y of the nearest object
    passed over as lower than *lowest*, or None) of the object whose top corner is nearest *expect*;
    (None, 0, cut, far) if none.

    Outlines with too few corners, or cut by the window's top edge (another part behind, or the hand),
    or whose top lies lower in the picture than *lowest* (another part nearer the camera: the part
    cannot lie there), are passed over.
    """
    best, best_d, best_i, cut = None, math.inf, 0, False
    far, far_d = None, math.inf
    for o in objects:
        if len(o.corners) < MIN_CORNERS:
            continue
        ys = o.boundary[:, 1]
        if int(ys.min()) <= y0 + CUT_MARGIN:
            cut = True
            continue
        i = int(np.argmin(o.corners[:, 1]))
        top = o.corners[i].astype(float)
        dist = float(np.hypot(*(top - expect)))
        if top[1] > lowest:
            if dist < far_d:
                far, far_d = float(top[1]), dist
            continue
        if dist < best_d:
            best, best_d, best_i = o, dist, i
    return best, best_i, cut, far
