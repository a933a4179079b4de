"""The constants of the stereo head's ground motions (thesis §6.4, §7.5, appendix A's head-*).

What ``head-centre``, ``head-horizontal``, ``head-vertical`` and ``head-zoom``
may know besides their devices (§3.3): a first guess of how far the image
moves per degree of turn (refined by every turn they make, so the lens need
not be known), how centred is centred, and how big their steps start.  None
of it is a camera calibration or a pose.
"""
from __future__ import annotations

#: The family every chapter-6 module is registered in.
FAMILY = "active"
#: The head's two cameras, as the cell names them (the stereo head's, left first; §6.2).
CAMERAS = ("left", "right")

#: Pixels of image motion per degree of pan or tilt that head-centre starts from: a 7.5 mm lens on a
#: half-inch CCD digitised 512 px wide is about 10 px per degree.  Each turn's observed shift refines
#: it (a secant), within GAIN_RANGE, so a wrong guess costs a move, not a failure.
PX_PER_DEG = 10.0
GAIN_RANGE = (3.0, 40.0)
#: The least turn (degrees) whose observed shift is used to refine the gain (smaller ones are noise).
GAIN_MIN_TURN = 0.5
#: head-centre is done when the target is within this share of the image width of the centre.
CENTRE_TOL = 0.012
#: The largest turn (degrees) of one head-centre move.
MAX_TURN = 15.0
#: head-centre gives up after this many turns.
CENTRE_TRIES = 10

#: mm: the first step of head-horizontal and head-vertical (§7.5: "dx is small step"), and its bounds.
STEP = 20.0
STEP_RANGE = (4.0, 80.0)
#: Pixels the target may be seen to shift by one step before the next step is halved (it must stay
#: in view, §7.5), and below which the next step grows by half.
SHIFT_MAX = 40.0
SHIFT_MIN = 12.0
#: mm: the first step of head-zoom along the line of sight, and the share its shapes' size may grow
#: (linearly, sqrt of the area) in one step before the next is halved, or below which it grows.
ZOOM_STEP = 20.0
GROWTH_MAX = 0.15
GROWTH_MIN = 0.04
#: A head-horizontal/-vertical/-zoom makes at most this many steps.
MAX_STEPS = 60
