"""Where chapter 6's stereo head starts, drawn per seed (thesis §6.3, §6.5, figure 6-4).

"First, the vision system looks from a distance to get an overall view of the
work cell and to locate the blocks" (§6.3); then ``view-separate`` moves the
head until no camera sees the two blocks merged into one shape (§6.5).  For
that module to have work to do, a good share of runs must start with one
camera looking along the line through the two blocks, so that in its image
the near block covers part of the far one and their outlines merge (figure
6-4: "the left camera registers no occlusion, the right camera registers an
occlusion").

The draw (``[stereo.start]`` of a cell file, :class:`StereoStart`) is the
person who set the cell up, so it may look at the truth: with probability
``occluded`` the left or the right eye is put on the line through the two
blocks (off it by up to ``jitter`` degrees seen from the blocks' midpoint),
``distance`` from that midpoint and ``pitch`` below it; otherwise the head's
line of sight takes a heading anywhere in ``heading``.  Either way the head
centre looks at the blocks' midpoint, off by up to ``aim`` mm.  Nothing of it
is told to somass.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.camera import sight
from sim.head import Aim


@dataclass(frozen=True)
class StereoStart:
    """The ranges the head's start is drawn in (mm, degrees); ``drawn = false`` keeps ``[stereo]``'s fixed start."""

    drawn: bool = False
    distance: tuple[float, float] = (550.0, 750.0)   #: mm from the head's centre to the blocks' midpoint
    pitch: tuple[float, float] = (20.0, 35.0)        #: degrees the head looks down
    heading: tuple[float, float] = (-160.0, -20.0)   #: degrees from +x of the line of sight, for a free start
    occluded: float = 0.5                            #: the share of starts with one eye on the blocks' line
    jitter: float = 3.0                              #: degrees off that line (seen from the midpoint)
    aim: float = 15.0                                #: ± mm of the fixation point off the midpoint (x, y)


@dataclass(frozen=True)
class StartDraw:
    """What a seed drew (truth: for tests and notes, never for modules)."""

    aim: Aim                      #: the head centre's aim
    along: str | None             #: the eye put on the blocks' line ("left"/"right"), or None for a free start
    midpoint: tuple[float, float, float]


def _point(v: np.ndarray) -> tuple[float, float, float]:
    return float(v[0]), float(v[1]), float(v[2])


def _eye_offset(heading: float, half: float) -> np.ndarray:
    """The head's image-right direction (horizontal) times *half* the baseline, for a line of sight *heading*."""
    h = math.radians(heading)
    return half * np.array([math.sin(h), -math.cos(h), 0.0])


def draw(rng: np.random.Generator, start: StereoStart, blocks: list[tuple[float, float, float]],
         baseline: float) -> StartDraw:
    """The head's start for these *blocks* (their true centres; the first two make the line)."""
    if len(blocks) < 2:
        raise ValueError("a drawn stereo start needs two blocks on the table (their line is what may occlude)")
    a, b = np.asarray(blocks[0], float), np.asarray(blocks[1], float)
    mid = (a + b) / 2.0
    u = rng.uniform(0.0, 1.0)
    dist = float(rng.uniform(*start.distance))
    pitch = float(rng.uniform(*start.pitch))
    target = mid + np.array([*rng.uniform(-start.aim, start.aim, 2), 0.0])
    if u < start.occluded:
        side = "left" if rng.uniform() < 0.5 else "right"
        d = b - a
        line = math.degrees(math.atan2(d[1], d[0]))
        end = line if rng.uniform() < 0.5 else line + 180.0      # the end of the line the eye stands beyond
        az = math.radians(end + float(rng.uniform(-start.jitter, start.jitter)))
        eye = mid + dist * np.array([math.cos(math.radians(pitch)) * math.cos(az),
                                     math.cos(math.radians(pitch)) * math.sin(az), math.sin(math.radians(pitch))])
        # the head's centre is half the baseline to the side of that eye, looking at the target
        s = 1.0 if side == "left" else -1.0        # the left eye is at centre - half·x, so centre = eye + half·x
        centre = eye.copy()
        for _ in range(6):
            aim = Aim.towards(centre, target)
            centre = eye + s * _eye_offset(aim.heading, baseline / 2.0)
        return StartDraw(Aim.towards(centre, target), side, _point(mid))
    heading = float(rng.uniform(*start.heading))
    centre = target - dist * sight(heading, pitch)
    return StartDraw(Aim.towards(centre, target), None, _point(mid))
