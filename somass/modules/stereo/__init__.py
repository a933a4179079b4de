"""Chapter 5's modules: uncalibrated stereo visual servoing of the RTX (thesis §5, §7.4, appendix A).

Two fixed cameras whose poses and lenses nobody knows watch the hand and the
blocks.  A point is represented in image space as p = (x_L, x_R, y_L); the
RTX is moved in its own motor coordinates m = (m1, m2, m3).  Three small
moves of the hand give J with p ≈ J m (``calibrate``, equation 5.6), and the
hand is servoed on the image error through J⁻¹: horizontally until it stops
moving (``hand-move-above-stereo``), then down half the remaining distance
(``hand-move-down-half-stereo``), again above, a rotation parallel to the
block on one camera, and a blind descent by the z that J gives (``pick``).
Stacking is blind, at a predefined place and heights (``put-on``, §5.3.2).

One concept per file: ``views`` (the values passed between the modules),
``seeing`` (the picture-level routines on both cameras), ``find_hand``,
``calibrate``, ``servo``, ``rotate``, ``motion`` (the ground motions),
``blocks`` (``get-three-blocks``), ``pick``, ``put_on``, ``stack``.
"""
