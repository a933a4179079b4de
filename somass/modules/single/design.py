"""Constants of the single-camera modules' own design, shared by several of them (thesis §4.4.3, §4.8, §7.3).

What a module may know besides the plan's locations and its devices (§3.3):
heights and speeds it was built for.  The hand's size is not here: it comes
from the cell (``ctx.hand_shape``).  Constants that belong to one module are
in that module's file.
"""
from __future__ import annotations

from somass.geometry import Transform

FAMILY = "single"       #: the family the catalogue lists these modules under

H = 40.0                #: mm the hand descends to the approach plane, which is h above the part's top (§4.4.3)
NEAR = 10.0             #: mm above the part's top where the hand ends (the "near point", §7.3)
SPEED = 10.0            #: mm/s, the speed of reach's motions (§4.8)
MARKER_HEIGHT = 105.0   #: mm the marker's centre is above the tool point (the hand's own geometry)
MARKER = "green"        #: the colour of the hand marker (§4.5)
PX_PER_DEG = 16.0       #: the head's empirical gain: image pixels per degree of pan or tilt (§7.3)
PROBE_CLEAR = 3.0       #: mm the fingertips start above the part's top when feeling for it
PROBE_STEP = 4.0        #: mm per step towards the camera when the top face is not under the fingers
#: The meeting place in the hand's coordinates when the cell names none (the default cell's hand home,
#: where the RTX's "home" aims; §4.8: "a predetermined position ... represented in the two robots").
MEETING = Transform.xyz_rz(0.0, 300.0, 300.0, 0.0)
