"""What the single-camera modules pass each other, and the picture-level helpers they share (thesis §4.4-4.6).

The values: the fingertips and edges in the image, the servo's state, what
``reach`` found; and the small picture operations of ``find-hand``,
``find-part`` and ``camera-track-tips``.  No module is registered here.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from somass.vision.blobs import Blob
from somass.vision.motion import changed, subtract_pictures
from somass.vision.pipeline import grey

WHITE_CHROMA = 28       #: a colourless pixel's channels differ by less than this (grey levels)
#: pixels: a boundary further than this from its corner-to-corner chord is not one straight edge (a digital
#: straight line stays within about a pixel of the chord between two of its own pixels).  It was 2: a gentle
#: bend where a neighbouring cube's side carries on almost in line with the top face's edge (the ell seen
#: 26° down, reach-accuracy seed 3 trial 1: 1.3 px off the chord, the chord 2° off the face's edge) was taken
#: for the edge, and a low view turns 2° in the picture into 5° or more on the table.
STEP_PX = 1.0
FINGER_CHANGE = 12      #: grey levels of difference between the closed and open pictures that mark a finger
FINGER_GROW = 5         #: pixels: the finger regions are dilated by this square, so no finger edge is left
#: Of the fingertip line (0 at the open left tip, 1 at the open right one), the share next to each open tip
#: whose changed pixels are taken from the closed picture: the pixels nearer where an open finger was than
#: where the closed fingers are (the jaw's middle, 0.5).  The closed fingers' image lies within 0.31-0.69
#: (their 8 mm thickness and, 30° off head-on, their 20 mm width, of a 68 mm span); an open one's within
#: ±0.13 of its tip.  Without the split, a changed region joining an open tip to the middle (the hand's
#: shadow, from 54° down: default cell seed 802, b2) pasted the closed fingertips into the picture, and
#: find-part took them for the part.
OPEN_SHARE = 0.25
TRACK_MARGIN_MIN = 24   #: pixels: the least margin round both fingertips in the tracking window
MIN_FIT_POINTS = 4      #: boundary points needed to re-aim a stepped edge by a line fit
FIT_ACCURACY = 0.01     #: cv2.fitLine's radius and angle accuracy (its documented usual value)
MIN_FIT_DISTANCE = 2.0  #: pixels: boundary points nearer the corner than this are left out of the fit


@dataclass(frozen=True)
class Tips:
    """The two fingertips in the image: left and right by image x (pixels)."""

    left: Blob
    right: Blob

    @property
    def mid(self) -> np.ndarray:
        """The image of the tool point (the midpoint between the fingertips, §7.3)."""
        return 0.5 * (np.asarray(self.left.centroid) + np.asarray(self.right.centroid))

    @property
    def vector(self) -> np.ndarray:
        return np.asarray(self.right.centroid) - np.asarray(self.left.centroid)

    @property
    def span(self) -> float:
        return float(np.linalg.norm(self.vector))


@dataclass(frozen=True)
class ImageEdge:
    """A straight edge of the part's outline in the image (pixels)."""

    start: tuple[float, float]
    end: tuple[float, float]

    @property
    def vector(self) -> np.ndarray:
        return np.asarray(self.end, float) - np.asarray(self.start, float)

    @property
    def midpoint(self) -> np.ndarray:
        return 0.5 * (np.asarray(self.start, float) + np.asarray(self.end, float))

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.vector))


@dataclass(frozen=True)
class PartView:
    """What ``find-part`` saw: the top corner of the part below the hand and its two edges there.

    ``edge`` is the one most parallel to the fingertips in the image (appendix
    A); ``other`` is kept so that ``hand-approach`` can choose again once it
    has estimated the image map T (the ±40° extension of §4.8).
    """

    corner: tuple[float, float]
    edge: ImageEdge
    other: ImageEdge | None
    tips: Tips
    threshold: int


@dataclass
class Servo:
    """The state ``hand-approach`` carries between its steps, and what it counted."""

    tips: Tips
    T: np.ndarray | None = None
    moves: int = 0                      #: hand-move-above moves in all
    first_moves: int = 0                #: moves of the first hand-move-above
    moves_to_2mm: int = 0               #: moves until the estimated error was under 2 mm (§4.7)
    rotations: int = 0
    recoveries: int = 0                 #: fingertip tracks lost and found again (hand-move-track-improve)
    threshold: int = 0                  #: the fingertip threshold in use
    log: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class ReachResult:
    """What ``reach`` found: where the part's grasped cube is, and how many moves it took."""

    x: float
    y: float
    yaw: float
    moves: int
    first_moves: int
    moves_to_2mm: int
    rotations: int
    recoveries: int
    elevation: float                    #: degrees, the camera's elevation as the module estimated it
    edge: str                           #: which top edge was used: "fingertips" or "map" (changed by T)


def white(bgr: np.ndarray) -> np.ndarray:
    """The grey level where a pixel is colourless, 0 elsewhere: white paint, not wood (§4.3, §4.6).

    "The fingertips are painted white" while the wood is reddish; a bright
    wooden face near a fingertip would otherwise capture its tracking window.
    """
    b, g, r = (bgr[..., i].astype(np.int16) for i in range(3))
    chroma = np.maximum(np.maximum(b, g), r) - np.minimum(np.minimum(b, g), r)
    return np.where(chroma < WHITE_CHROMA, grey(bgr), 0).astype(np.uint8)


def without_fingers(tips: Tips, closed: np.ndarray, opened: np.ndarray) -> np.ndarray:
    """The picture with the fingers open, where the open fingers are replaced by what the closed-finger
    picture shows there: neither finger hides the part (a steep view puts them over it, §4.7).

    Only the changed pixels nearer an open finger's place than the jaw's middle are replaced
    (:data:`OPEN_SHARE`): where the closed fingers are, the open picture already shows what lies there."""
    moved = changed(subtract_pictures(closed, opened), FINGER_CHANGE, 1)
    moved = cv2.dilate(moved, np.ones((FINGER_GROW, FINGER_GROW), np.uint8))
    n, labels = cv2.connectedComponents(moved, connectivity=8)
    out = opened.copy()
    t = _along_tips(tips, labels.shape)
    for b, near in ((tips.left, t < OPEN_SHARE), (tips.right, t > 1.0 - OPEN_SHARE)):
        x, y = (int(round(v)) for v in b.centroid)
        if 0 <= y < labels.shape[0] and 0 <= x < labels.shape[1] and labels[y, x] > 0:
            region = (labels == labels[y, x]) & near
            out[region] = closed[region]
    return out


def _along_tips(tips: Tips, shape: tuple[int, ...]) -> np.ndarray:
    """Each pixel's place along the open fingertip line: 0 at the left tip's centroid, 1 at the right's.

    The fingers move along the jaw axis, whose image is that line, so this tells an open finger's pixels
    (near 0 or 1) from the closed fingers' (near 0.5), whatever else changed between the two pictures.
    """
    u = tips.vector
    n2 = float(u @ u)
    if n2 <= 0.0:
        return np.full(shape[:2], 0.5)
    ys, xs = np.indices(shape[:2], dtype=float)
    lx, ly = tips.left.centroid
    return ((xs - lx) * u[0] + (ys - ly) * u[1]) / n2


def track_window(tips: Tips, frame: tuple[int, int]) -> tuple[int, int, int, int]:
    xs = [b.bbox[0] for b in (tips.left, tips.right)] + [b.bbox[0] + b.bbox[2] for b in (tips.left, tips.right)]
    ys = [b.bbox[1] for b in (tips.left, tips.right)] + [b.bbox[1] + b.bbox[3] for b in (tips.left, tips.right)]
    m = max(TRACK_MARGIN_MIN, max(tips.left.bbox[2], tips.left.bbox[3], tips.right.bbox[2], tips.right.bbox[3]))
    x0, y0 = max(0, int(min(xs)) - m), max(0, int(min(ys)) - m)
    x1, y1 = min(frame[0], int(max(xs)) + m), min(frame[1], int(max(ys)) + m)
    return (x0, y0, max(1, x1 - x0), max(1, y1 - y0))


def top_edges(outline, corner_i: int, min_length: float, fit: float) -> tuple[ImageEdge, ImageEdge] | None:
    """The two edges at corner *corner_i*: to the nearest corner each way that is at least *min_length* off
    (noise on a small outline splits one straight edge at spurious corners)."""
    c = outline.corners.astype(float)
    k = len(c)
    if k < 3:
        return None
    here = c[corner_i]

    def off_line(a: np.ndarray, b: np.ndarray, q: np.ndarray) -> float:
        d = b - a
        n = float(np.hypot(*d))
        return abs(float(d[0] * (q[1] - a[1]) - d[1] * (q[0] - a[0]))) / n if n > 0 else float(np.hypot(*(q - a)))

    def walk(step: int) -> tuple[float, float] | None:
        """The next corner; past a too-near one only if it lies on the line (noise), not at a real step."""
        j = 1
        while j < k:
            q = c[(corner_i + step * j) % k]
            if float(np.hypot(*(q - here))) >= min_length:
                return (float(q[0]), float(q[1]))
            nxt = c[(corner_i + step * (j + 1)) % k]
            if off_line(here, nxt, q) > 2.0:
                return (float(q[0]), float(q[1]))      # a real corner: the edge is short, let the caller judge
            j += 1
        return None

    before, after = walk(-1), walk(1)
    if before is None or after is None or before == after:
        return None
    start = (float(here[0]), float(here[1]))
    return (ImageEdge(start, fitted_end(outline, corner_i, -1, before, fit)),
            ImageEdge(start, fitted_end(outline, corner_i, 1, after, fit)))


def fitted_end(outline, corner_i: int, step: int, end: tuple[float, float], reach: float) -> tuple[float, float]:
    """The edge's far end re-aimed along the line fitted to the boundary next to the corner.

    The corner worm smooths over a small step in the outline (a cube behind the handle, half hidden),
    so a corner-to-corner line can cut across two edges; the first stretch of boundary from the corner
    belongs to one.
    """
    b = outline.boundary.astype(float)
    n = len(b)
    i0 = int(outline.corner_index[corner_i])
    here = b[i0]
    e = np.asarray(end, float)
    chord = e - here
    length = float(np.hypot(*chord))
    if length <= 0:
        return end
    # the boundary between the two corners: straight (keep the chord, the better estimate) or stepped?
    dev, pts = 0.0, []
    for j in range(1, n):
        q = b[(i0 + step * j) % n]
        if float(np.hypot(*(q - e))) < 1.0:
            break
        dev = max(dev, abs(float(chord[0] * (q[1] - here[1]) - chord[1] * (q[0] - here[0]))) / length)
        d = float(np.hypot(*(q - here)))
        if MIN_FIT_DISTANCE <= d <= reach:
            pts.append(q)
    if dev < STEP_PX or len(pts) < MIN_FIT_POINTS:
        return end
    vx, vy, _, _ = cv2.fitLine(np.asarray(pts + [here], np.float32), cv2.DIST_L2, 0, FIT_ACCURACY, FIT_ACCURACY).ravel()
    u = np.array([vx, vy], float)
    if float(u @ (np.asarray(end) - here)) < 0:
        u = -u
    q = here + u * length
    return (float(q[0]), float(q[1]))
