"""Seeing the tips of the two white triangles in one picture (thesis §5.3.1, figure 5-2; §5.4, chapter 8).

"The tips of two triangles were detected in both cameras" (§5.3.1).  The
binary picture of white paint (chapter 4's ``white``) has the two cards in it,
and the hand's white fingertips; a card is told from a fingertip by its shape:
across the rows of its blob, a triangle's width falls in a straight line to
nothing at its tip, a fingertip's does not.  The hand's card points down, the
table's up, so which is which needs no other knowledge.

A tip is not the extreme pixel of its blob (anti-aliasing, noise and the
other card's tip nearby make that a pixel off) but where the card's two edges
meet: the image of a straight edge is straight, so along the rows the card's
width and its middle are linear in the row; fitted over the card's middle
rows (not the tip's, not the base's), the row where the width is zero is the
tip's, and the middle there its x.  The width is summed from each pixel's
share of white (its grey level between the cloth's and the card's), so it is
sub-pixel.  When the tips come within a pixel the two cards are one blob, a
bow tie: it is cut at its waist and each half fitted on its own rows.

Pure functions of a frame: the modules grab the frames.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from somass.modules.single.views import grey, white
from somass.modules.stereo.design import WHITE_LEVEL
from somass.vision.blobs import find_blobs

MIN_CARD_AREA = 150     #: pixels: a smaller white blob is no card (a 36 x 40 mm card at 70 cm is 800-2000 px)
MIN_ROWS = 10           #: a card spans at least this many rows
#: the share of a card's rows, from its widest row to its tip, left out of the edge fit at the tip (they may
#: hold the other card's tip), and the rows left out next to the widest row (the base edge's blur)
TIP_SHARE, BASE_MARGIN = 0.25, 2
#: a triangle's width, fitted, reaches zero within this share of its rows (plus 2 px) of its blob's end
END_SHARE = 0.15
#: the width at the narrow end of the fitted rows is at most this share of the widest row (a fingertip's
#: blob is nearly as wide at its bottom as at its top)
NARROW = 0.6
#: a bow tie's waist is at most this share of the narrower of its two halves' widest rows
WAIST = 0.35
MAX_RMS = 1.0           #: pixels: a card's widths fit their line this well (its edges are straight)
BORDER = 2              #: pixels: a blob this close to the picture's edge is cut by it, not seen whole


@dataclass(frozen=True)
class Tip:
    """A card's tip in one picture: (x, y) pixels, how it points, and how well its edges fitted (rms px)."""

    x: float
    y: float
    down: bool           #: the tip points down (the hand's card) or up (the table's)
    rows: int            #: rows the fit used
    rms: float

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x, self.y)


def coverage(bgr: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Each pixel's share of white (0..1) in and round the blob *mask*: its grey between the cloth's and the card's."""
    g = grey(bgr).astype(np.float32) if bgr.ndim == 3 else bgr.astype(np.float32)
    inner = cv2.erode(mask, np.ones((3, 3), np.uint8))
    ring = (cv2.dilate(mask, np.ones((7, 7), np.uint8)) > 0) & (cv2.dilate(mask, np.ones((3, 3), np.uint8)) == 0)
    fg = float(np.median(g[inner > 0])) if inner.any() else float(g[mask > 0].max())
    bg = float(np.median(g[ring])) if ring.any() else 0.0
    share = np.clip((g - bg) / max(fg - bg, 1.0), 0.0, 1.0)
    near = cv2.dilate(mask, np.ones((3, 3), np.uint8)) > 0
    return np.where(near, share, 0.0)


def fit_tip(share: np.ndarray, rows: np.ndarray, down: bool) -> Tip | None:
    """The tip of a triangle pointing *down* (or up) whose rows (image y) are *rows* of the share picture.

    None when the rows are not a triangle's (too few, not narrowing to a point at the right end).
    """
    if len(rows) < MIN_ROWS:
        return None
    xs = np.arange(share.shape[1], dtype=float)
    width = share[rows].sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mid = (share[rows] * xs).sum(axis=1) / np.maximum(width, 1e-9)
    # the card's base is its widest row (seen from the side, the base edge slants across a few rows):
    # the edges are fitted between the base and the tip, clear of both
    k = int(np.argmax(width))
    if down:
        n = len(rows) - k
        lo, hi = k + BASE_MARGIN, k + int(round((1.0 - TIP_SHARE) * n))
    else:
        n = k + 1
        lo, hi = int(round(TIP_SHARE * n)), k - BASE_MARGIN + 1
    use = np.arange(max(lo, 0), min(hi, len(rows)))
    use = use[width[use] > 1.0]
    if len(use) < MIN_ROWS:
        return None
    y = rows[use].astype(float)
    b, a = np.polyfit(y, width[use], 1)
    if (b >= 0) if down else (b <= 0):
        return None
    y_tip = -a / b
    end = rows[-1] if down else rows[0]
    if abs(y_tip - end) > END_SHARE * n + 2.0 or n < MIN_ROWS:
        return None
    narrow_end = a + b * (y[-1] if down else y[0])
    if narrow_end > NARROW * float(width.max()):
        return None
    d, c = np.polyfit(y, mid[use], 1)
    rms = float(np.sqrt(np.mean((a + b * y - width[use]) ** 2)))
    if rms > MAX_RMS:
        return None
    return Tip(float(c + d * y_tip), float(y_tip), down, len(use), rms)


def _waist(width: np.ndarray) -> int | None:
    """The row index of a bow tie's waist: a narrow row with wide rows on both sides, or None."""
    n = len(width)
    if n <= 2 * MIN_ROWS:
        return None
    k = int(np.argmin(width[MIN_ROWS:n - MIN_ROWS])) + MIN_ROWS
    if width[k] <= WAIST * min(width[:k].max(), width[k:].max()):
        return k
    return None


def tips(bgr: np.ndarray) -> tuple[list[Tip], list[Tip]]:
    """The cards' tips in a colour frame: (pointing down, pointing up), each list largest card first."""
    w = white(bgr)
    h, wd = w.shape
    downs: list[tuple[int, Tip]] = []
    ups: list[tuple[int, Tip]] = []
    for blob in find_blobs((w > WHITE_LEVEL).astype(np.uint8), min_area=MIN_CARD_AREA):
        x, y, bw, bh = blob.bbox
        if x < BORDER or y < BORDER or x + bw > wd - BORDER or y + bh > h - BORDER:
            continue
        x0, y0 = max(x - 3, 0), max(y - 3, 0)
        x1, y1 = min(x + bw + 3, wd), min(y + bh + 3, h)
        labels = (w[y0:y1, x0:x1] > WHITE_LEVEL).astype(np.uint8)
        n, lab = cv2.connectedComponents(labels, connectivity=8)
        # the component that is this blob: the largest in its box
        sizes = np.bincount(lab.ravel(), minlength=n)
        sizes[0] = 0
        mask = (lab == int(np.argmax(sizes))).astype(np.uint8)
        share = coverage(bgr[y0:y1, x0:x1], mask)
        rows = np.nonzero(mask.any(axis=1))[0]
        # one card to a blob: pointing down or up, whichever fits more rows (the slanting base of a card
        # seen from the side narrows too, over a few rows)
        fits = [t for t in (fit_tip(share, rows, True), fit_tip(share, rows, False)) if t is not None]
        found = [(blob.area, max(fits, key=lambda t: t.rows))] if fits else []
        if not found:
            k = _waist(share[rows].sum(axis=1))
            if k is not None:
                upper, lower = fit_tip(share, rows[:k], True), fit_tip(share, rows[k:], False)
                found = [(blob.area, t) for t in (upper, lower) if t is not None]
        for area, t in found:
            t = Tip(t.x + x0, t.y + y0, t.down, t.rows, t.rms)
            (downs if t.down else ups).append((area, t))
    by_size = lambda pairs: [t for _, t in sorted(pairs, key=lambda p: -p[0])]   # noqa: E731
    return by_size(downs), by_size(ups)
