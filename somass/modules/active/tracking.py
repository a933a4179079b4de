"""Choosing the features to track: the most similar shape, through merges and splits (thesis §6.8, §3.6.1).

"If there is more than one object in the window, we choose to track the
object that is most similar (in shape) to the previous target.  The success
relies on the assumption that the object will not change its appearance
suddenly.  There is one case when this is not true.  This is when the motion
of the camera head causes the image of two objects to merge into one shape
... or when one shape becomes separated into two.  We treat this as a
special case by choosing to focus on the new shape (if they merge) or vice
versa when it separates" (§6.8).

Our reading of "vice versa" (the passage is ambiguous): on a merge the track
follows the merged shape and remembers what it was following before; on the
split that undoes it, it goes back to the piece most like that remembered
shape, not to whichever piece happens to be larger.  A target that is not
found near where it was is searched for over the whole frame before the
module gives up (§3.6.1: a lost target is looked for again).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from somass.modules.active.seeing import Shape

#: A shape this many times the target's area, over where the target was, is the target merged with another.
MERGE_GROWTH = 1.5
#: A merged target that now shows pieces each under this share of its area has split.
SPLIT_SHRINK = 0.8
#: Pixels: how far a target may move between two looks (a head step of some 20 mm at 40 cm is about 30 px;
#: a servo move of the hand about as much; twice that for a margin).
RADIUS = 80.0


@dataclass(frozen=True)
class Track:
    """What is followed in one camera: the target now, and what it was before it merged, if it has."""

    shape: Shape
    before_merge: Shape | None = None
    event: str = "found"        #: "found", "kept", "merged", "split" or "refound"

    @property
    def centroid(self) -> tuple[float, float]:
        return self.shape.centroid

    @property
    def merged(self) -> bool:
        return self.before_merge is not None


def _inside(p: tuple[float, float], s: Shape, margin: float = 4.0) -> bool:
    x, y, w, h = s.bbox
    return x - margin <= p[0] <= x + w + margin and y - margin <= p[1] <= y + h + margin


def follow(track: Track, found: list[Shape], radius: float | None = RADIUS, expect=(0.0, 0.0)) -> Track | None:
    """The track after one more look at *found* (the shapes seen now); None when the target is lost.

    *expect* is how far the target should have moved in the image since the last look (pixels), when the
    caller knows (a servo move's prediction); *radius* None searches the whole of *found*.
    """
    last = track.shape
    at = (last.centroid[0] + expect[0], last.centroid[1] + expect[1])
    near = [s for s in found if radius is None or math.dist(s.centroid, at) <= radius or _inside(at, s)]
    if not near:
        return None
    grown = [s for s in near if s.area >= MERGE_GROWTH * last.area and _inside(at, s)]
    if grown:       # two outlines became one: follow the new shape, remember the old target
        s = max(grown, key=lambda g: g.area)
        return Track(s, track.before_merge or last, "merged")
    if track.before_merge is not None:
        pieces = [s for s in near if s.area <= SPLIT_SHRINK * last.area]
        if pieces and len(pieces) == len(near):     # the merged shape came apart: back to the old target
            was = track.before_merge
            s = max(pieces, key=lambda p: (p.similarity(was), -math.dist(p.centroid, at)))
            return Track(s, None, "split")

    def score(s: Shape) -> float:
        d = math.dist(s.centroid, at) / (radius if radius else 1000.0)
        return s.similarity(last) - 0.25 * d
    return replace(track, shape=max(near, key=score), event="kept")


def refind(track: Track, window_found: list[Shape], full_found, expect=(0.0, 0.0)) -> Track | None:
    """Follow in the window's shapes; failing that, over the whole frame (*full_found*: a callable that
    grabs it, so the full frame is only taken when needed, §3.6.1)."""
    t = follow(track, window_found, RADIUS, expect)
    if t is not None:
        return t
    t = follow(track, full_found(), None, expect)
    return replace(t, event="refound") if t is not None else None
