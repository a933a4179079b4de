"""The SOMASS sensorless behavioural modules (thesis §4.1.3, §7.2; Malcolm 1987).

SOMASS copes with uncertainty without sensors, by constrained motion (Mason
1985): a straight edge sweeps a part into a known place (``zpatget``), snaps
of the closing fingers centre it in the grasp (``zget``, ``zpick``), a small
table serves for regrasps (``zmanip``), and padding gaps left by the planner
absorb the parts' dimensional tolerance (``zput``).  The exact meaning of
every argument is in ``docs/module-arguments.md``.

Only the specifications are registered so far; each implementation raises
:class:`~somass.registry.NotImplementedYet` until its issue lands.
"""
from __future__ import annotations

from somass.registry import NotImplementedYet, behaviour, param

_FAMILY = "somass"


@behaviour(
    "sinit",
    objective="Initialise the cell: open the fingers, lift the sweeping edge, raise the hand to its safe height "
              "and send the camera head home.",
    params=(),
    assumptions=("the arm is calibrated and free to move",),
    failures=("the arm cannot reach its safe height",),
    section="§4.1.3, fig. 4-5",
    family=_FAMILY,
)
def sinit(ctx):
    raise NotImplementedYet("sinit")


@behaviour(
    "zjustz",
    objective="Justify a location's height: set loc's z to n cubes (the grasp point of the grasped cube's top face).",
    params=(
        param("loc", "transform", "inout", "the part's nominal location (its z is rewritten)"),
        param("n", "real", "in", "height of the grasped cube's top face above loc's surface, cube units"),
    ),
    assumptions=("the part rests on the table in the presentation the cell file names",),
    failures=("n is not a positive number of cubes",),
    section="§4.1.3, fig. 4-5",
    family=_FAMILY,
)
def zjustz(ctx, loc, n):
    raise NotImplementedYet("zjustz")


@behaviour(
    "zpcalc",
    objective="Calculate a put-down location in the assembly: loc := origin : TRANS(x*cube + padx, y*cube + pady, 0).",
    params=(
        param("origin", "transform", "in", "where the assembly is built (centre)"),
        param("loc", "transform", "out", "the put-down location it defines (bN.put)"),
        param("x", "real", "in", "x of the grasped cube's centre from origin, cube units"),
        param("y", "real", "in", "y of the grasped cube's centre from origin, cube units"),
        param("padx", "real", "in", "padding gap added along x, mm (a multiple of gap)"),
        param("pady", "real", "in", "padding gap added along y, mm (a multiple of gap)"),
        param("mode", "symbol", "in", "how the part is released (drop: let go a little above its support)"),
    ),
    assumptions=("the planner's offsets leave gaps large enough for the parts' tolerance (fig. 4-3)",),
    failures=("mode is not a put-down mode the module knows",),
    section="§4.1.2, §4.1.3, fig. 4-5",
    family=_FAMILY,
)
def zpcalc(ctx, origin, loc, x, y, padx, pady, mode):
    raise NotImplementedYet("zpcalc")


@behaviour(
    "zpatget",
    objective="Centre a part at a known location by sweeping it with a straight edge from four sides "
              "(two sweeps constrain x, two constrain y).",
    params=(
        param("loc", "transform", "in", "the part's nominal location; the part ends up aligned with it"),
        param("e1", "transform", "in", "edge orientation of the first pass (hand at loc:e1; edge along its x)"),
        param("lo1", "real", "in", "low face of the bottom layer across the first pass's edge, cube units"),
        param("hi1", "real", "in", "high face of the bottom layer across the first pass's edge, cube units"),
        param("e2", "transform", "in", "edge orientation of the second pass"),
        param("lo2", "real", "in", "low face across the second pass's edge, cube units"),
        param("hi2", "real", "in", "high face across the second pass's edge, cube units"),
    ),
    assumptions=("the part lies within about ±30 mm and ±40° of loc (§4.8)",
                 "nothing else lies within the sweep area",
                 "motions are slow enough to be quasi-static (50-100 mm/s, §4.8)"),
    failures=("the edge meets an obstacle before the end of a sweep",),
    section="§4.1.3, fig. 4-6, §7.2",
    family=_FAMILY,
)
def zpatget(ctx, loc, e1, lo1, hi1, e2, lo2, hi2):
    raise NotImplementedYet("zpatget")


@behaviour(
    "zget",
    objective="Pick up the part at loc, centring it in the grasp with two snaps in orthogonal directions "
              "across the faces of its top cube.",
    params=(param("loc", "transform", "in", "the grasp: the part's location composed with the grasp rotation"),),
    assumptions=("the part is at loc within the snap's capture range (zpatget or reach put it there)",
                 "the part has a single cube on top"),
    failures=("the fingers close on nothing",),
    section="§4.1.3, fig. 4-7, §7.2",
    family=_FAMILY,
)
def zget(ctx, loc):
    raise NotImplementedYet("zget")


@behaviour(
    "zpick",
    objective="Pick up the part at loc with a single snap (for zed, which has two cubes on top).",
    params=(param("loc", "transform", "in", "the grasp: the part's location composed with the grasp rotation"),),
    assumptions=("the part is at loc within the snap's capture range",),
    failures=("the fingers close on nothing",),
    section="§4.1.3",
    family=_FAMILY,
)
def zpick(ctx, loc):
    raise NotImplementedYet("zpick")


@behaviour(
    "zmanip",
    objective="Regrasp: put the held part down on the small regrasp table with one grasp and pick it up "
              "again with another.",
    params=(
        param("table", "transform", "in", "the regrasp table's location"),
        param("g1", "transform", "in", "hand orientation for the put-down on the table"),
        param("x1", "real", "in", "put-down offset on the table along x, cube units"),
        param("y1", "real", "in", "put-down offset on the table along y, cube units"),
        param("z1", "real", "in", "put-down grasp height above the regrasp table's top, cube units"),
        param("g2", "transform", "in", "hand orientation for the pick-up from the table"),
        param("x2", "real", "in", "pick-up offset on the table along x, cube units"),
        param("y2", "real", "in", "pick-up offset on the table along y, cube units"),
        param("z2", "real", "in", "pick-up grasp height above the regrasp table's top, cube units"),
    ),
    assumptions=("the part is in the hand in the orientation the planner expects",
                 "the part is stable on the table during the regrasp (§7.2)"),
    failures=("the part is not held after the regrasp",),
    section="§4.1.3, §7.2",
    family=_FAMILY,
)
def zmanip(ctx, table, g1, x1, y1, z1, g2, x2, y2, z2):
    raise NotImplementedYet("zmanip")


@behaviour(
    "zput",
    objective="Put the held part down into the assembly at loc and release it.",
    params=(param("loc", "transform", "in", "the put-down: bN.put composed with the grasp rotation"),),
    assumptions=("the part is held in the right orientation",
                 "the place is surrounded by gaps large enough for the parts' tolerance"),
    failures=("the hand is empty",),
    section="§4.1.3, §7.2",
    family=_FAMILY,
)
def zput(ctx, loc):
    raise NotImplementedYet("zput")
