"""The stereo family's name and the constants its modules share (thesis §5.3, §5.4, §7.4)."""
from __future__ import annotations

FAMILY = "stereo"

#: The two cameras, as the stereo cell names them (``[devices] fixed``): p = (x_L, x_R, y_L) (§5.2).
LEFT, RIGHT = "left", "right"
CAMERAS = (LEFT, RIGHT)

#: A pixel is wood where its red exceeds its blue by this many grey levels: the unpainted blocks are
#: reddish, the cloth grey-black and the fingertips white (measured on the stereo cell's frames: the cloth
#: stays under 10 at its brightest, a block's darkest face above 20).
WOOD_REDNESS = 15
#: A wooden blob smaller than this (pixels) is not a block: a 40 mm block at 70 cm is some 2000-5000 px.
MIN_BLOCK_AREA = 400
#: A fingertip's white blob has at least this many pixels (a 20 x 16 mm tip at 70 cm is about 150).
MIN_TIP_AREA = 12
#: A pixel is white paint where it is this bright (grey level) and colourless (chapter 4's ``white``): the tips
#: turned from the lamp read about 110 in the right camera, the brightest cloth about 75 (stereo cell, seed 3).
WHITE_LEVEL = 88
#: Closing the wood mask with a square of this side (pixels) joins a block's faces across the grain.
WOOD_CLOSING = 3
