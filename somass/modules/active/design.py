"""The active family's name and the constants its view and mating modules share (thesis §6.5-§6.9).

What these modules may know besides their devices (§3.3): how they see a
block (the stereo family's wood colour, reused: the blocks are chapter 5's),
and thresholds of their own design.  Constants that belong to one module are
in that module's file.
"""
from __future__ import annotations

FAMILY = "active"

#: The stereo head's two cameras, as the cell names them (chapter 5's names: ``pick`` and ``calibrate`` are
#: reused unchanged, §6.3, and grab these).
LEFT, RIGHT = "left", "right"
CAMERAS = (LEFT, RIGHT)

#: The head's own name in the cell (``[devices.heads]``): the Adept carrying the stereo head (§6.2).
HEAD = "adept"

#: A wooden region smaller than this (pixels) is not a block: a 40 mm block at the head's farthest start
#: (about 90 cm, 560 px focal) is some 600 px; a sliver of a block at the edge of a frame is less.
MIN_SHAPE_AREA = 250

#: Degrees from the image vertical within which an outline edge is a vertical edge (§5.4's ±15°).
VERTICAL_TOL = 15.0
#: Pixels: an outline edge shorter than this is noise, not an edge of a block (§5.4).
MIN_EDGE = 8.0
#: Pixels: the polygon approximating an outline keeps within this of it.
OUTLINE_EPS = 1.5
