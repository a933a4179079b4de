"""Segmentation and boundary tracing (thesis §8.3, figure 8-6).

The tracer is the thesis's: an observer sits between the pixels at the edge of
an object, keeps the object on its right, and looks at the two pixels ahead,
L (ahead-left) and R (ahead-right):

====  ====  =========================================================
 L     R    action
====  ====  =========================================================
 X     X    turn right
 X     O    report R and go ahead
 O     O    report L and turn left (a diagonal move)
 O     X    the same (so the observer never walks *into* the object)
====  ====  =========================================================

(X background, O object.)  It stops on returning to the start with the start's
heading.  With only four headings it reports an 8-connected boundary: a move
ahead gives one of the four right-angle steps, a left turn one of the four
diagonal ones.  It inspects two pixels a move and never the same pixel twice
in one move (§8.3).

The state is the current boundary pixel C and a heading h; the pixel to the
left of C is always background.  L = C + h + left(h) and R = C + h.  The
tracer is inherently sequential; it runs on a flat ``bytes`` copy of a
zero-padded binary image so each look is one index (the padding means the
observer never steps off the frame).

Start points come from a raster scan that, to ignore small noise, accepts an
object pixel only where at least ``k`` + 1 consecutive object pixels begin
(§8.3: the run "must be greater than k").  The scan is vectorised (the
row runs come from one difference of the flat buffer), and objects already
traced are filled into a mask so their other rows, and their holes, do not
start a second trace.
"""
from __future__ import annotations

from array import array
from dataclasses import dataclass
from functools import lru_cache
from itertools import repeat

import cv2
import numpy as np

from somass.vision.histogram import Window


@dataclass(frozen=True, eq=False)
class Binary:
    """A thresholded image, zero-padded by one pixel, ready for the tracer (§8.2.1, §8.3).

    ``mask`` is the padded ``uint8`` 0/1 array; ``origin`` is the (x, y) of the
    unpadded image's first pixel in the full frame (non-zero for a window).
    """

    mask: np.ndarray
    origin: tuple[int, int] = (0, 0)

    @property
    def width(self) -> int:
        """Padded width (the row stride of the flat buffer)."""
        return int(self.mask.shape[1])

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) of the unpadded image."""
        return int(self.mask.shape[1]) - 2, int(self.mask.shape[0]) - 2


def binarise(image: np.ndarray, threshold: float, window: Window | None = None) -> Binary:
    """Segment by global threshold: object pixels are those > *threshold* (§8.2.1).

    Works on a window (x, y, w, h) of the frame as well as the whole frame;
    coordinates reported later are always in the full frame.
    """
    if image.ndim != 2:
        raise ValueError(f"binarise needs a grey image, not shape {image.shape}")
    x0 = y0 = 0
    if window is not None:
        H, W = image.shape
        x, y, w, h = (int(v) for v in window)
        x0, y0 = max(x, 0), max(y, 0)
        x1, y1 = min(x + w, W), min(y + h, H)
        if x1 <= x0 or y1 <= y0:
            raise ValueError(f"window {tuple(window)} does not overlap the {W}x{H} image")
        image = image[y0:y1, x0:x1]
    H, W = image.shape
    m = np.zeros((H + 2, W + 2), np.uint8)
    if image.dtype == np.uint8 and threshold == threshold:
        # cv2.threshold's "> T" on 8-bit pixels, written straight into the padded frame
        # (it compares with ⌊T⌋, the same test for integer pixels; NaN takes numpy's path).
        t = min(max(float(threshold), -1.0), 255.0)       # beyond the 8-bit range all or none are > T
        cv2.threshold(image, t, 1, cv2.THRESH_BINARY, dst=m[1:-1, 1:-1])
    else:
        np.greater(image, threshold, out=m[1:-1, 1:-1].view(bool))
    return Binary(m, (x0, y0))


def trace(binary: Binary, start: tuple[int, int], max_steps: int | None = None) -> np.ndarray:
    """Trace one outer boundary from *start*, the thesis's observer (§8.3, figure 8-6).

    Args:
        binary: from :func:`binarise`.
        start: (x, y) in the full frame of an object pixel whose left neighbour is background
            (what the raster scan hits first).
        max_steps: a guard against a corrupt image (default 4 × the padded pixel count).

    Returns:
        ``int32`` array N×2 of (x, y), the closed 8-connected boundary, object on the
        tracer's right (clockwise on the screen, y down), first point not repeated at the end.
    """
    Wp = binary.width
    x, y = start
    c0 = (y - binary.origin[1] + 1) * Wp + (x - binary.origin[0] + 1)
    flat = binary.mask.reshape(-1)
    if not (0 <= c0 < flat.size) or not flat[c0]:
        raise ValueError(f"trace start {start} is not an object pixel")
    if flat[c0 - 1]:
        raise ValueError(f"trace start {start} has an object pixel on its left; start where the scan enters the object")
    return _xy(binary, _trace_rules(flat.tobytes(), Wp, c0, max_steps or 4 * flat.size))


def _trace_rules(img: bytes, Wp: int, c0: int, max_steps: int) -> list[int]:
    """The observer's loop, one rule a step, on a flat padded 0/1 buffer; flat indices (§8.3)."""
    return _trace_turns(img, Wp, c0, max_steps)[0]


_WRAP = 1024     #: heading tables repeat this many times, so an unreduced heading indexes them directly


@lru_cache(maxsize=16)
def _heading_tables(Wp: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """Flat offsets of R (ahead) and L (ahead-left) for each heading, repeated ``_WRAP`` times.

    Indexing with the running heading h (rights − lefts, not reduced mod 4; negative indices
    wrap too) gives the same offsets as ``h % 4``, so the loop spends no operation on the modulo.
    """
    return (-Wp, 1, Wp, -1) * _WRAP, (-Wp - 1, 1 - Wp, Wp + 1, Wp - 1) * _WRAP


def _trace_turns(img: bytes, Wp: int, c0: int, max_steps: int) -> tuple[list[int], int]:
    """The observer's loop; also returns right turns minus left turns: +4 round an object, −4 round a hole.

    The same rules as :func:`_trace_turns_mod`, one step at a time, with the heading kept
    unreduced (it is then the turn count itself).  A boundary that winds more than
    ``_WRAP`` quarter turns one way before unwinding (a tight spiral) runs off the tables
    and is traced again by :func:`_trace_turns_mod`.
    """
    ahead, diag = _heading_tables(Wp)
    c, h = c0, 0            # the scan enters from the left: background is west, so heading north
    out = [c0]
    append = out.append
    try:
        for _ in repeat(None, max_steps):
            d = c + diag[h]
            if img[d]:                      # L is object (OO or OX): report L, turn left
                c = d
                h -= 1
                append(c)
                if c == c0 and not h & 3:
                    break
            else:
                d = c + ahead[h]
                if img[d]:                  # XO: report R and go ahead
                    c = d
                    append(c)
                    if c == c0 and not h & 3:
                        break
                else:                       # XX: turn right
                    h += 1
                    if c == c0 and not h & 3:
                        break
        else:
            raise RuntimeError("boundary tracer did not return to its start (corrupt image?)")
    except IndexError:
        return _trace_turns_mod(img, Wp, c0, max_steps)
    if len(out) > 1 and out[-1] == c0:
        out.pop()
    return out, h


def _trace_turns_mod(img: bytes, Wp: int, c0: int, max_steps: int) -> tuple[list[int], int]:
    """The observer's loop with the heading reduced mod 4 every turn (the reference form)."""
    # headings 0..3 = north, east, south, west (image y grows downwards)
    ahead = (-Wp, 1, Wp, -1)
    # L = C + ahead[h] + ahead[left(h)], left(h) = (h + 3) % 4
    diag = (-Wp - 1, 1 - Wp, Wp + 1, Wp - 1)
    c, h = c0, 0            # the scan enters from the left: background is west, so heading north
    out = [c0]
    append = out.append
    rights = lefts = 0
    for _ in repeat(None, max_steps):
        d = c + diag[h]
        if img[d]:                      # L is object (OO or OX): report L, turn left
            c = d
            h = (h + 3) & 3
            lefts += 1
            append(c)
            if c == c0 and h == 0:
                break
        else:
            d = c + ahead[h]
            if img[d]:                  # XO: report R and go ahead
                c = d
                append(c)
                if c == c0 and h == 0:
                    break
            else:                       # XX: turn right
                h = (h + 1) & 3
                rights += 1
                if h == 0 and c == c0:
                    break
    else:
        raise RuntimeError("boundary tracer did not return to its start (corrupt image?)")
    if len(out) > 1 and out[-1] == c0:
        out.pop()
    return out, rights - lefts


def _xy(binary: Binary, flat: list[int]) -> np.ndarray:
    idx = np.asarray(flat, dtype=np.int64)
    ys, xs = np.divmod(idx, binary.width)
    out = np.empty((idx.size, 2), np.int32)
    out[:, 0] = xs - 1 + binary.origin[0]
    out[:, 1] = ys - 1 + binary.origin[1]
    return out


def start_candidates(binary: Binary, k: int) -> np.ndarray:
    """Flat indices, in raster order, where a run of more than *k* object pixels begins (§8.3).

    The scan of §8.3 vectorised: the padded buffer starts and ends with
    background, so its 0→1 and 1→0 transitions alternate, and each run's width
    is the distance between a pair.
    """
    flat = binary.mask.reshape(-1)
    t = np.flatnonzero(flat[1:] != flat[:-1])
    s, e = t[0::2], t[1::2]
    return s[(e - s) > k] + 1


def find_boundaries(binary: Binary, k: int = 3, max_objects: int | None = None) -> list[np.ndarray]:
    """Scan for objects more than *k* pixels wide and trace each one's outer boundary (§8.3).

    Objects come out in scan order, top to bottom by their first row.  Each
    outline traced is filled into a mask, so a later run start inside it —
    another row of the same object, the edge of a hole in it (wood grain
    below the threshold makes many), or anything inside such a hole — is
    skipped without tracing.  Should a hole's edge be met before its object's
    outline (an object whose top rows are all too thin), it is traced, found
    to wind the wrong way (the hole is on the observer's left), and dropped.
    Outlines of fewer than three points are dropped as noise.
    """
    cands = start_candidates(binary, k)
    if cands.size == 0:
        return []
    img = binary.mask.tobytes()
    Wp = binary.width
    limit = 4 * len(img)
    done = np.zeros_like(binary.mask)
    dflat = done.reshape(-1)
    out: list[np.ndarray] = []
    ox, oy = binary.origin
    shifted = ox != 0 or oy != 0
    pending = cands
    while pending.size:
        c = int(pending[0])
        b, turns = _trace_turns(img, Wp, c, limit)
        idx = np.frombuffer(array("i", b), np.int32)    # faster than np.asarray for a list of ints
        rest = pending[1:]
        if turns > 0 and len(b) > 2:
            pts = np.empty((idx.size, 2), np.int32)
            np.divmod(idx - (Wp + 1), Wp, out=(pts[:, 1], pts[:, 0]))   # unpadded (x, y)
            if rest.size:
                cv2.fillPoly(done, [pts], 1, offset=(1, 1))
            if shifted:
                pts += (ox, oy)
            out.append(pts)
            if max_objects is not None and len(out) >= max_objects:
                break
        else:
            dflat[idx] = 1
        pending = rest[dflat[rest] == 0] if rest.size else rest   # drop every start inside what is traced now
    return out
