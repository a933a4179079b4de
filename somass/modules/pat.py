"""Patting: pushing the finished assembly together (thesis §4.1.2; Salmon 1989).

"When all parts are assembled, the final assembly can be pushed together;
this operation is called *patting*" (§4.1.2).  The planner leaves padding
gaps so each part can be put down (figure 4-3); they all lie on the +x and
+y sides of a part's unpadded place (``somass/planner/padding.py``: a part is
shifted a whole number of gaps further than the part before it along each
axis).  ``zpat`` closes them, one level and one axis at a time: it pushes the
level's high face in to the unpadded figure's face, which closes the gaps,
then its low face out to the figure's low face, which brings back a part that
rode too far on its support (a part rests on others by friction to them,
docs/architecture.md §6: when the level below closes, what stands on it goes
along).  The planner calls it bottom level first, for x then y, so each level
is pushed with everything below it already closed.

On the table level it pushes with the sweeping edge (as zpatget does, the
edge rides on the table and reaches only the bottom layer), the hand high
enough for the fingers to pass over the figure.  Above it the edge cannot
reach, so it pushes with the closed fingers, row by row: their tips just
above the level below, the 16 mm face of the closed pair square to the push,
centred on the row so they touch neither neighbouring row.

Like the other SOMASS modules it is blind (§4.1.3): it knows the faces the
plan gives it, the cube, the hand's nominal size and its own speeds.
"""
from __future__ import annotations

import math

from somass.geometry import Transform
from somass.modules import sensorless as _z
from somass.registry import ModuleFailure, behaviour, param

_FAMILY = "somass"

#: mm past the figure's face the pushers stop: the parts' tolerance (±0.3 mm a cube, three cubes
#: a row in the default cell) must not be squeezed between two pushes from opposite sides.
PAT_TOL = 0.5
#: mm beyond the stop a push starts: more than the widest padding the planner leaves (two finger gaps of
#: 26 mm stacked on a few 2 mm gaps: 56 mm in the bench) and the put errors.
PAT_START = 70.0
#: mm/s, a push until PAT_SLOW short of its stop: zpatget's sweep speed.
PAT_FAST = 80.0
#: mm before the stop where a push slows down to PAT_SPEED.
PAT_SLOW = 10.0
#: mm/s, the end of a push: as slow as the end of a zpatget sweep, so a part pushed stops where it is left.
PAT_SPEED = 30.0
#: mm, the hand's height while the edge pushes the table level: the edge still reaches the table (its
#: spring's 200 mm stroke) and the fingertips (8 mm below the tool point) pass over a figure up to 180 mm high.
EDGE_Z = 190.0
#: mm the fingertips' bottom is kept above the level they push (so they pass over the level below).
TIP_LIFT = 5.0
#: mm the force-limited z axis may be stopped above the push height before the module says it landed on a cube.
LANDED = 2.0


@behaviour(
    "zpat",
    objective="Pat one level of the finished assembly along one axis: push its high face in to the unpadded "
              "figure's face, closing the padding gaps, then its low face back to the figure's low face.",
    params=(
        param("origin", "transform", "in", "where the assembly is built (centre): the figure's cells around it"),
        param("e", "transform", "in", "pusher orientation, as zpatget's: the edge lies along the x axis of "
                                      "origin:e and pushes across it (RZ(90) pushes along x, RZ(0) along y)"),
        param("k", "real", "in", "the level pushed, cubes above the table (0: the table level, with the edge)"),
        param("lo", "real", "in", "the level's low face across the pusher, cube units from origin (unpadded)"),
        param("hi", "real", "in", "the level's high face across the pusher, cube units from origin (unpadded)"),
        param("olo", "real", "in", "low end of the rows pushed, along the pusher, cube units from origin"),
        param("ohi", "real", "in", "high end of the rows pushed, along the pusher, cube units from origin"),
    ),
    assumptions=("every part has been put down, padded on its +x and +y sides only (the planner's gaps, fig. 4-3)",
                 "the level's faces are flat over the rows named: every row of level k in [olo, ohi] ends at lo "
                 "and hi (a recessed row is its own call)",
                 "no cube of the two levels above k lies beyond level k's faces in the rows pushed (the fingers "
                 "reach two levels up)",
                 "the levels below k are already patted, and nothing but the padded parts lies within 80 mm "
                 "outside the faces",
                 "the figure is lower than 180 mm (the fingers pass over it while the edge pushes the table level)",
                 "a part resting on others is carried by them (friction to its supports) and stays on them"),
    failures=("the cell has no sweeping edge (level 0)",
              "the hand is holding a part",
              "k is not a whole number of levels >= 0, or lo > hi, or olo > ohi",
              "the rows are longer than the edge (level 0)",
              "the fingers landed on a cube at the start of a push (something lies beyond the face)"),
    requires=("hand-empty",), ensures=("hand-empty",),
    knows=("location: origin, where the assembly is built (centre)",
           "size: the unpadded figure's faces, level by level (lo, hi, olo, ohi)", "size: the cube, from the cell",
           "size: the hand's fingers (width, tip length), from the cell's [hand]",
           "speed: pushes at 80 mm/s, the last 10 mm at 30 mm/s, quasi-static", "height: the edge pushes with the hand at 190 mm"),
    senses=("z-force",), coupling="blind",
    section="§4.1.2, fig. 4-3, §4.1.3, §7.2",
    family=_FAMILY,
)
def zpat(ctx, origin, e, k, lo, hi, olo, ohi):
    return _zpat(ctx, origin, e, k, lo, hi, olo, ohi)


def _zpat(ctx, origin, e, k, lo, hi, olo, ohi):
    if not isinstance(origin, Transform) or not isinstance(e, Transform):
        raise ModuleFailure("zpat", "origin and e must be locations")
    k, lo, hi, olo, ohi = (float(v) for v in (k, lo, hi, olo, ohi))
    if k < 0 or not k.is_integer():
        raise ModuleFailure("zpat", f"k = {k:g} is not a whole number of levels >= 0")
    if lo > hi or olo > ohi:
        raise ModuleFailure("zpat", f"the faces are the wrong way round (lo {lo:g}, hi {hi:g}, olo {olo:g}, ohi {ohi:g})")
    arm, gripper, _ = _z._devices(ctx, "zpat")
    if gripper.holding:
        raise ModuleFailure("zpat", "the hand is holding a part")
    c = ctx.cube
    d, n, _axis = _z._axes(origin, e)
    m = origin.matrix[:2, 1 - _axis]
    # The hand's x axis along the push: the edge (along the hand's y) and the closed fingers' narrow face
    # are then both square to it.
    yaw = math.degrees(math.atan2(n[1], n[0]))
    if k == 0:
        edge = ctx.edge()
        if (ohi - olo) * c > edge.length:
            raise ModuleFailure("zpat", f"the rows span {(ohi - olo) * c:g} mm, more than the {edge.length:g} mm edge")
        gripper.open()
        gripper.wait()
        edge.lift()
        _pushes(ctx, arm, origin, n, m, yaw, lo * c, hi * c, [(olo + ohi) / 2 * c], edge.thickness / 2, EDGE_Z,
                edge)
    else:
        hs = ctx.hand_shape
        gripper.close()
        gripper.wait()
        if gripper.holding:
            raise ModuleFailure("zpat", "the fingers closed on something (the hand must be clear of the figure)")
        z = origin.position[2] + k * c + TIP_LIFT + hs.tip_length / 2
        rows = [(olo + 0.5 + i) * c for i in range(int(round(ohi - olo)))]
        _pushes(ctx, arm, origin, n, m, yaw, lo * c, hi * c, rows, hs.finger_width / 2, z, None)
        gripper.open()
        gripper.wait()
    _z._up(arm)
    return None


def _pushes(ctx, arm, origin, n, m, yaw, lo, hi, rows, half, z, edge) -> None:
    """High face first (the gaps close), then the low face (what rode too far comes back), row by row."""
    ox, oy, _ = origin.position

    def at(u: float, v: float) -> Transform:
        return Transform.xyz_rz(ox + u * n[0] + v * m[0], oy + u * n[1] + v * m[1], z, yaw)

    for side, face in ((1.0, hi), (-1.0, lo)):
        stop = face + side * (PAT_TOL + half)
        begin = stop + side * PAT_START
        _z._up(arm)
        first = at(begin, rows[0])
        _z._go(arm, _z._at_z(first, _z.SAFE_Z), _z.TRANSIT_SPEED)
        _z._go(arm, first, _z.TRANSIT_SPEED)
        stopped = arm.here().position[2] - z
        if stopped > LANDED:
            _z._up(arm)
            raise ModuleFailure("zpat", f"the fingers landed on a cube {stopped:.1f} mm above the push height "
                                        "at the start of a push (something lies beyond the face)")
        for v in rows:
            _z._go(arm, at(begin, v), _z.TRANSIT_SPEED)
            if edge is not None:
                edge.lower()
            _z._go(arm, at(stop + side * PAT_SLOW, v), PAT_FAST)
            _z._go(arm, at(stop, v), PAT_SPEED)
            if edge is not None:
                edge.lift()
            _z._go(arm, at(begin, v), _z.TRANSIT_SPEED)
