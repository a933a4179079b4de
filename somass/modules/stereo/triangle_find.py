"""``find-triangles-stereo``: the two triangles' tips in both cameras (thesis §5.3.1, figure 5-2).

"The tips of two triangles were detected in both cameras" (§5.3.1): one look
of each camera, the white cards' tips where their edges meet
(:mod:`~somass.modules.stereo.triangle_seeing`).  The hand's card is the one
pointing down, the table's the one pointing up; each tip becomes a point
(x_L, x_R, y_L, y_R).  No camera knows where the other is: the same tip is
the same card's in both because there is one card of each kind.
"""
from __future__ import annotations

from somass.modules.stereo.design import CAMERAS, FAMILY, LEFT
from somass.modules.stereo.devices import frames, motor_arm
from somass.modules.stereo.triangle_seeing import tips
from somass.modules.stereo.triangle_views import TrianglePair
from somass.registry import ModuleFailure, behaviour


@behaviour(
    "find-triangles-stereo",
    objective="Find the tips of the hand's triangle (pointing down) and the table's (pointing up) in both "
              "cameras: where each white card's two edges meet.",
    assumptions=("the two white triangles are whole in both views", "nothing else white in view is a triangle",
                 "the hand's triangle points down and the table's up in both images"),
    failures=("a triangle's tip is not seen in a camera",),
    requires=("camera-sees-hand",),
    knows=("size: the smallest card's blob in pixels",), senses=("stereo-cameras",), coupling="perception",
    section="§5.3.1, §5.4", family=FAMILY, level="ground",
    returns="TrianglePair: both tips (x_L, x_R, y_L, y_R)",
)
def find_triangles_stereo(ctx) -> TrianglePair:
    motor_arm(ctx, "find-triangles-stereo").wait()
    got = frames(ctx)
    seen = {}
    for cam in CAMERAS:
        down, up = tips(got[cam])
        for name, found in (("hand's triangle (tip down)", down), ("table's triangle (tip up)", up)):
            if not found:
                raise ModuleFailure("find-triangles-stereo", f"the {name} is not seen in the {cam} camera")
        seen[cam] = (down[0], up[0])
    (lh, lt), (rh, rt) = seen[LEFT], seen[CAMERAS[1]]
    return TrianglePair((lh.x, rh.x, lh.y, rh.y), (lt.x, rt.x, lt.y, rt.y))
