"""Single-camera behavioural modules: ``reach`` and its hierarchy (thesis §4.4-4.8, §7.3, §7.6, appendix A).

``reach`` replaces ``zpatget`` in a SOMASS plan (§4.8): instead of sweeping
the part to a known place, it looks for it with one uncalibrated camera on a
second robot (the RTX) that follows the hand, servoes the hand over it in
image coordinates, and updates the plan's location so that ``zget`` picks the
part where it really is (§7.3).  The exact meaning of its argument is in
``docs/module-arguments.md``; how it works is in ``docs/reach.md``.

Everything here learns about the world through the devices only: no camera
pose, no calibration, no world model (§4.2).  What the modules know besides
the plan's locations are the hand's nominal size (from the cell), and
constants of their own design (:mod:`.design`).

One concept a file: :mod:`.motion` (the robot motion ground modules),
:mod:`.hand` (find-hand, its marker and fingertips), :mod:`.tracking`
(fingertip tracking while the hand moves), :mod:`.head` (the camera head
following the hand), :mod:`.meeting`, :mod:`.face` (hand-face-camera),
:mod:`.servoing` (hand-move-above, hand-rotate-to-parallel), :mod:`.feel`
(hand-move-down-close), :mod:`.find_part`, :mod:`.approach`
(hand-approach), :mod:`.reach`; :mod:`.servo` is the servo's arithmetic,
:mod:`.views` the values the modules pass each other.  Importing this package
registers nothing: the registry discovers the modules (``somass.registry``).
"""
