"""The SOMASS sensorless behavioural modules (thesis §4.1.3, §7.2; Malcolm 1987).

SOMASS copes with uncertainty without sensors, by constrained motion (Mason
1985): a straight edge sweeps a part into a known place (``zpatget``), snaps
of the closing fingers centre it in the grasp (``zget``, ``zpick``), a small
table serves for regrasps (``zmanip``), and padding gaps left by the planner
absorb the parts' dimensional tolerance (``zput``).  The exact meaning of
every argument is in ``docs/module-arguments.md``.

The modules use only the devices of ``ctx.cell`` (the arm, its gripper and
the edge), the plan's arguments and constants of their own design (the safe
height, the sweep speeds and margins below).  None senses anything but the
finger sensor: that is SOMASS (§4.1.3).  A broken assumption that the finger
sensor or the force-limited z axis can notice stops the module with a
:class:`~somass.registry.ModuleFailure` naming it.
"""
from __future__ import annotations

import math

from somass.devices import MissingDevice
from somass.geometry import Transform
from somass.registry import ModuleFailure, behaviour, param

_FAMILY = "somass"


@behaviour(
    "sinit",
    objective="Initialise the cell: open the fingers, lift the sweeping edge, raise the hand to its safe height "
              "and send the camera head home.",
    params=(),
    assumptions=("the arm is calibrated and free to move",),
    failures=("the arm cannot reach its safe height",),
    ensures=("hand-empty",),
    knows=("height: the safe height the hand travels at, 200 mm", "location: the camera head's home"),
    senses=(), coupling="blind",
    section="§4.1.3, fig. 4-5",
    family=_FAMILY,
)
def sinit(ctx):
    return _sinit(ctx)


@behaviour(
    "zjustz",
    objective="Justify a location's height: set loc's z to n cubes (the grasp point of the grasped cube's top face).",
    params=(
        param("loc", "transform", "inout", "the part's nominal location (its z is rewritten)"),
        param("n", "real", "in", "height of the grasped cube's top face above loc's surface, cube units"),
    ),
    assumptions=("the part rests on the table in the presentation the cell file names",),
    failures=("n is not a positive number of cubes",),
    knows=("size: the cube, from the cell",),
    senses=(), coupling="computation",
    section="§4.1.3, fig. 4-5",
    family=_FAMILY,
)
def zjustz(ctx, loc, n):
    return _zjustz(ctx, loc, n)


@behaviour(
    "zpcalc",
    objective="Calculate a put-down location in the assembly: "
              "loc := origin : TRANS(x*cube + padx, row*cube + pady, height*cube), y read as row.height.",
    params=(
        param("origin", "transform", "in", "where the assembly is built (centre)"),
        param("loc", "transform", "out", "the put-down location it defines (bN.put)"),
        param("x", "real", "in", "x of the grasped cube's centre from origin, cube units"),
        param("y", "real", "in", "row.height: the grasped cube's row from origin and, after the point, "
                                 "its grasp height in cubes (plan56's 1.3 = row 1, height 3; a whole y: height 0)"),
        param("padx", "real", "in", "padding gap added along x, mm (a multiple of gap)"),
        param("pady", "real", "in", "padding gap added along y, mm (a multiple of gap)"),
        param("mode", "symbol", "in", "how the part is released (drop: let go a little above its support)"),
    ),
    assumptions=("the planner's offsets leave gaps large enough for the parts' tolerance (fig. 4-3)",),
    failures=("mode is not a put-down mode the module knows",
              "y is not row.height (a whole row and one digit of height)"),
    ensures=("gaps-around(loc)",),
    knows=("location: origin, where the assembly is built (centre)", "size: the cube, from the cell",
           "size: the padding gaps the planner chose (padx, pady: multiples of gap)"),
    senses=(), coupling="computation",
    section="§4.1.2, §4.1.3, fig. 4-5",
    family=_FAMILY,
)
def zpcalc(ctx, origin, loc, x, y, padx, pady, mode):
    return _zpcalc(ctx, origin, loc, x, y, padx, pady, mode)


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
                 "a cube of the bottom layer lies under loc (the grasp cube's)",
                 "an L-shaped bottom layer misses the corner opposite that cube or beside it along y "
                 "(every presentation of the default cell; one beside it along x may be left a quarter "
                 "turn out from the far corners of +40°)",
                 "nothing else lies within the sweep area (it pushes up to 60 mm past a face)",
                 "motions are slow enough to be quasi-static (50-100 mm/s, §4.8)"),
    failures=("the cell has no sweeping edge",
              "(sensorless: a part beyond its range is left out of place, and zget's snap finds it missing)"),
    requires=("hand-empty", "part-near-nominal(loc)"), ensures=("part-at-nominal(loc)",),
    knows=("location: loc, the part's nominal location", "size: the bottom layer's faces across each pass (lo, hi)",
           "speed: sweeps at 80 mm/s, quasi-static (§4.8)", "height: the edge 15 mm above the part's top"),
    senses=(), coupling="blind",
    section="§4.1.3, fig. 4-6, §7.2",
    family=_FAMILY,
)
def zpatget(ctx, loc, e1, lo1, hi1, e2, lo2, hi2):
    return _zpatget(ctx, loc, e1, lo1, hi1, e2, lo2, hi2)


@behaviour(
    "zget",
    objective="Pick up the part at loc, centring it in the grasp with two snaps in orthogonal directions "
              "across the faces of its top cube.",
    params=(param("loc", "transform", "in", "the grasp: the part's location composed with the grasp rotation"),),
    assumptions=("the part is at loc within the snap's capture range (zpatget or reach put it there)",
                 "the part has a single cube on top"),
    failures=("the part was not under the fingers at a snap (the jaw closed to less or more than a cube)",
              "the fingers landed on something above the grasp (the part was not under the fingers)",
              "the hand is already holding a part",
              "the part slipped out of the fingers while lifting"),
    requires=("hand-empty", "part-at-nominal(loc)"), ensures=("part-in-hand",),
    breaks=("hand-empty", "part-at-nominal(loc)", "part-near-nominal(loc)"),
    knows=("location: loc, where the part was put", "size: the cube (the jaw must close to it within 2.5 mm)",
           "height: the slow descent starts 20 mm above the grasp"),
    senses=("finger-sensor", "z-force"), coupling="blind",
    section="§4.1.3, fig. 4-7, §7.2",
    family=_FAMILY,
)
def zget(ctx, loc):
    return _pick(ctx, "zget", loc, snaps=2)


@behaviour(
    "zpick",
    objective="Pick up the part at loc with a single snap (for zed, which has two cubes on top).",
    params=(param("loc", "transform", "in", "the grasp: the part's location composed with the grasp rotation"),),
    assumptions=("the part is at loc within the snap's capture range",),
    failures=("the part was not under the fingers at the snap",
              "the fingers landed on something above the grasp",
              "the hand is already holding a part"),
    requires=("hand-empty", "part-at-nominal(loc)"), ensures=("part-in-hand",),
    breaks=("hand-empty", "part-at-nominal(loc)", "part-near-nominal(loc)"),
    knows=("location: loc, where the part was put", "size: the cube (the jaw must close to it within 2.5 mm)"),
    senses=("finger-sensor", "z-force"), coupling="blind",
    section="§4.1.3",
    family=_FAMILY,
)
def zpick(ctx, loc):
    return _pick(ctx, "zpick", loc, snaps=1)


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
    failures=("the hand is empty",
              "the part was stopped more than half a cube above its place on the regrasp table",
              "the fingers landed on the part before the regrasp (it fell over on the table)",
              "the part was not under the fingers at the regrasp",
              "the part slipped out of the fingers after the regrasp"),
    requires=("part-in-hand",), ensures=("part-in-hand",),
    knows=("location: table, the regrasp table", "size: the cube", "height: the hand backs off 60 mm after a release"),
    senses=("finger-sensor", "z-force"), coupling="blind",
    section="§4.1.3, §7.2",
    family=_FAMILY,
)
def zmanip(ctx, table, g1, x1, y1, z1, g2, x2, y2, z2):
    return _zmanip(ctx, table, g1, x1, y1, z1, g2, x2, y2, z2)


@behaviour(
    "zput",
    objective="Put the held part down into the assembly at loc and release it.",
    params=(param("loc", "transform", "in", "the put-down: bN.put composed with the grasp rotation"),),
    assumptions=("the part is held in the right orientation",
                 "the place is surrounded by gaps large enough for the parts' tolerance"),
    failures=("the hand is empty", "loc pitches the wrist (a put-down is vertical)",
              "the part was stopped above its place (known height): something is in the way, it would topple"),
    requires=("part-in-hand", "gaps-around(loc)"), ensures=("hand-empty", "part-placed(loc)"),
    breaks=("part-in-hand",),
    knows=("location: loc, the put-down place", "size: the cube (a part stopped a third of it high is in the way)"),
    senses=("finger-sensor", "z-force"), coupling="blind",
    section="§4.1.3, §7.2",
    family=_FAMILY,
)
def zput(ctx, loc):
    return _zput(ctx, loc)


# --- implementation -----------------------------------------------------------
# Constants of the modules' own design (docs/architecture.md §2: a module knows its own
# heights and speeds, never the world's state).

SAFE_Z = 200.0        #: mm, the height the hand travels at between operations (sinit)
TRANSIT_SPEED = 300.0  #: mm/s, free motions
SWEEP_SPEED = 80.0     #: mm/s, sweeps: quasi-static, 50-100 mm/s in SOMASS (§4.8)
TOUCH_SPEED = 20.0     #: mm/s, the last part of a descent onto a part to grasp
PUT_SPEED = 100.0      #: mm/s, a put-down's descent, until the force-limited z axis is stopped
APPROACH = 20.0        #: mm above the goal where the slow descent starts
SWEEP_CLEAR = 15.0     #: mm the tool point is kept above the part's top while sweeping
SWEEP_START = 40.0     #: mm beyond the nominal face where a sweep starts (covers ±30 mm, plus 0.35 of the part's width for its turn)
SETTLE = 6.0           #: mm, the end of a sweep, done slowly
SETTLE_SPEED = 30.0    #: mm/s (a part pushed at this speed slides on 0.1 mm)
SWEEP_START_AGAIN = 12.0  #: mm, where the sweeps of the second round start
PRE_PUSH = 60.0        #: mm past the nominal face the squaring pushes of an L-bottomed part go (±30 mm, and the turn)
BACK_OFF = 60.0        #: mm the hand withdraws along its own axis after a release on the regrasp table
WIDTH_TOL = 2.5        #: mm, how far the closed jaw may read from the nominal cube and still hold one


def _devices(ctx, name: str, edge: bool = False):
    cell = ctx.cell
    if cell.hand is None or cell.gripper is None:
        raise ModuleFailure(name, "the cell has no arm with a gripper")
    if edge and cell.edge is None:
        raise ModuleFailure(name, "the cell has no sweeping edge")
    return cell.hand, cell.gripper, cell.edge


def _go(arm, loc: Transform, speed: float) -> None:
    arm.speed = speed
    arm.move_to(loc)
    arm.wait()


def _at_z(loc: Transform, z: float) -> Transform:
    x, y, _ = loc.position
    return loc.shift(0.0, 0.0, z - loc.position[2])


def _tool(ctx, loc: Transform) -> Transform:
    """The tool point for a location whose z is the grasp point (top face of the grasped cube)."""
    return loc.shift(0.0, 0.0, -ctx.cube / 2.0)


def _up(arm, z: float = SAFE_Z) -> None:
    """Straight up (or down) to height *z*, keeping x, y and the hand's orientation."""
    here = arm.here()
    _go(arm, _at_z(here, z), TRANSIT_SPEED)


def _descend(arm, goal: Transform, speed: float = TOUCH_SPEED, approach: float | None = APPROACH) -> float:
    """Down to *goal*: fast to *approach* above it, then at *speed*, force limited.

    Returns how far above *goal* the z axis was stopped (0 when it got there).
    """
    if approach is not None:
        _go(arm, goal.shift(0.0, 0.0, approach), TRANSIT_SPEED)
    _go(arm, goal, speed)
    return arm.here().position[2] - goal.position[2]


def _travel(arm, goal: Transform, approach_dir=(0.0, 0.0, 1.0), distance: float = 0.0) -> None:
    """From wherever the hand is to *goal*, going via the safe height.

    The hand rises, turns into *goal*'s orientation over the point it will
    come down to (``goal`` moved by *distance* along *approach_dir*), and
    comes down there; the last stretch into *goal* is left to the caller.
    """
    _up(arm)
    start = goal.shift(*(distance * c for c in approach_dir))
    _go(arm, _at_z(start, max(SAFE_Z, start.position[2])), TRANSIT_SPEED)


def _check_grip(ctx, name: str, what: str) -> None:
    g = ctx.gripper()
    w = g.width
    if not g.holding or abs(w - ctx.cube) > WIDTH_TOL:
        raise ModuleFailure(name, f"the part was not under the fingers at the {what} "
                                  f"(the jaw closed to {w:.1f} mm for a {ctx.cube:g} mm cube)")


def _sinit(ctx):
    arm, gripper, edge = _devices(ctx, "sinit")
    gripper.open()
    gripper.wait()
    if edge is not None:
        edge.lift()
    _up(arm)
    try:
        head = ctx.head_of()   # the head carrying the cell's camera goes home too, if the cell has one
    except MissingDevice:
        head = None
    if head is not None:
        try:
            head.move_to("home")
            head.wait()
        except (KeyError, ValueError) as exc:
            raise ModuleFailure("sinit", f"the camera head cannot go home ({exc})") from None
    return None


def _zjustz(ctx, loc, n):
    n = float(n)
    if not n > 0:
        raise ModuleFailure("zjustz", f"n must be a positive number of cubes, not {n:g}")
    cur = loc.get()
    if not isinstance(cur, Transform):
        raise ModuleFailure("zjustz", f"{loc.name} is not a location")
    loc.set(_at_z(cur, n * ctx.cube))
    return None


def _zpcalc(ctx, origin, loc, x, y, padx, pady, mode):
    if not isinstance(origin, Transform):
        raise ModuleFailure("zpcalc", "origin is not a location")
    if isinstance(mode, bool) or not isinstance(mode, (int, float)) or not math.isfinite(mode) or mode < 0:
        raise ModuleFailure("zpcalc", f"mode {mode!r} is not a put-down mode it knows (drop)")
    c = ctx.cube
    row, height = split_row_height(float(y))
    loc.set(origin @ Transform.trans(float(x) * c + float(padx), row * c + float(pady), height * c))
    return None


def split_row_height(y: float) -> tuple[float, int]:
    """zpcalc's second number, ``row.height``: the row in cubes and the grasp height in cubes.

    plan56's numbers are the evidence (docs/module-arguments.md): ``-1.2``,
    ``1.2``, ``1.3``, ``1.5`` are the front row at grasp height 2, and the back
    row at heights 2, 3 and 5 — exactly the heights at which its parts tile
    the chair.  A whole number (the somass planner's plans) has height 0: the
    put location keeps the origin's height until ``zjustz`` sets it.
    """
    row = float(math.trunc(y))
    frac = abs(y - row)
    height = int(round(frac * 10))
    if abs(frac * 10 - height) > 1e-6:
        raise ModuleFailure("zpcalc", f"y = {y:g} is not row.height (a whole row and one digit of height)")
    return row, height


def _axes(loc: Transform, e: Transform):
    """For one zpatget pass: the unit vectors (in the table plane, world frame) of the
    edge's line and of the loc axis it constrains, and which loc axis that is (0 x, 1 y)."""
    o = loc @ e
    d = o.matrix[:2, 0]
    lx, ly = loc.matrix[:2, 0], loc.matrix[:2, 1]
    if abs(d @ lx) < abs(d @ ly):   # the edge lies along loc's y: it constrains x
        return d, lx, 0
    return d, ly, 1


def _sweep_program(r1, r2, c):
    """The sweeps of one zpatget: (pass, side, push past the nominal face in mm, start distance in mm).

    *r1*, *r2* are the bottom layer's (lo, hi) across each pass, in mm; *c* the cube.  The
    last round is always figure 4-6's: x low, x high, y low, y high, started
    close.  What comes before squares the part up, and how depends on the
    box the arguments describe (a module knows its arguments, nothing else):

    * a bar (one pass spans a single cube): pushed broadside first, from
      both sides, then end on.  A long part pushed end on turns
      unpredictably; pushed on its long side it squares up (Mason).
    * a box more than a cube both ways (the L-tromino bottoms of fork3, left
      and right): its hull may have a diagonal face where a corner cube is
      missing, and at 40° a sweep squares the part against that diagonal
      (a stable push orientation, Goldberg 1993) and leaves it 45° or 90°
      off.  The faces through the grasp cube (the cube under loc, always
      there) are pushed first, y then x then y again, each PRE_PUSH past its
      nominal place so that even a part disturbed away from the edge is
      pushed far enough to turn square; only then the far faces.  Which
      corner is missing the module cannot know: pushing y first copes with a
      missing corner opposite the grasp cube or beside it along y (every
      presentation of the default cell); one beside it along x is squared
      too, except from the far corners of +40° (docs/execution.md).
    """
    w = (r1[1] - r1[0], r2[1] - r2[0])
    out = []
    if min(w) > 1.5 * c:
        sy = 1.0 if abs(r2[1] - c / 2) < 1e-6 else -1.0
        sx = 1.0 if abs(r1[1] - c / 2) < 1e-6 else -1.0
        st = SWEEP_START + 0.35 * w[0]
        out += [(1, sy, PRE_PUSH, st), (0, sx, PRE_PUSH, st), (1, sy, PRE_PUSH, st),
                (1, -sy, 0.0, st + PRE_PUSH), (0, -sx, 0.0, st + PRE_PUSH)]
    else:
        broadside = sorted((0, 1), key=lambda k: -w[1 - k])
        for k in broadside:
            out += [(k, -1.0, 0.0, SWEEP_START + 0.35 * w[1 - k]), (k, 1.0, 0.0, SWEEP_START + 0.35 * w[1 - k])]
    for k in (0, 1):
        out += [(k, -1.0, 0.0, SWEEP_START_AGAIN), (k, 1.0, 0.0, SWEEP_START_AGAIN)]
    return out


def _zpatget(ctx, loc, e1, lo1, hi1, e2, lo2, hi2):
    """The sweeps of the edge (figure 4-6): a squaring round, then low and high side of x, then of y."""
    arm, gripper, edge = _devices(ctx, "zpatget", edge=True)
    c = ctx.cube
    edge.lift()
    gripper.open()
    gripper.wait()
    gx, gy, gz = loc.position
    ranges = [(float(lo1) * c, float(hi1) * c), (float(lo2) * c, float(hi2) * c)]
    es = (e1, e2)
    z = gz + SWEEP_CLEAR
    thick = edge.thickness
    for k, side, push, start_off in _sweep_program(*ranges, c):
        d, n, axis = _axes(loc, es[k])
        lo, hi = ranges[k]
        olo, ohi = ranges[1 - k]
        m = loc.matrix[:2, 1 - axis]
        mid = (olo + ohi) / 2.0
        # The hand's y axis carries the edge; turn it along d.
        yaw = math.degrees(math.atan2(d[1], d[0])) - 90.0
        face = lo if side < 0 else hi
        stop = face + side * thick / 2.0 - side * push
        begin = stop + side * (start_off + push)
        p0 = (gx + begin * n[0] + mid * m[0], gy + begin * n[1] + mid * m[1])
        p1 = (gx + stop * n[0] + mid * m[0], gy + stop * n[1] + mid * m[1])
        here = arm.here()
        if here.position[2] < z + 1.0:
            _go(arm, _at_z(here, z + 60.0), TRANSIT_SPEED)
        _go(arm, Transform.xyz_rz(p0[0], p0[1], z + 60.0, yaw), TRANSIT_SPEED)
        _go(arm, Transform.xyz_rz(p0[0], p0[1], z, yaw), TRANSIT_SPEED)
        edge.lower()
        # Slow for the last few mm, so the part does not slide on past the face.
        q = (p1[0] + side * SETTLE * n[0], p1[1] + side * SETTLE * n[1])
        _go(arm, Transform.xyz_rz(q[0], q[1], z, yaw), SWEEP_SPEED)
        _go(arm, Transform.xyz_rz(p1[0], p1[1], z, yaw), SETTLE_SPEED)
        edge.lift()
        _go(arm, Transform.xyz_rz(p0[0], p0[1], z, yaw), TRANSIT_SPEED)
    _up(arm)
    return None


def _pick(ctx, name: str, loc, snaps: int):
    """zget (two snaps, figure 4-7) and zpick (one)."""
    arm, gripper, _ = _devices(ctx, name)
    if not isinstance(loc, Transform):
        raise ModuleFailure(name, "loc is not a location")
    if gripper.holding:
        raise ModuleFailure(name, "the hand is already holding a part")
    tool = _tool(ctx, loc)
    gripper.open()
    gripper.wait()
    _travel(arm, tool)
    stopped = _descend(arm, tool)
    if stopped > 2.0:
        raise ModuleFailure(name, f"the fingers landed on something {stopped:.1f} mm above the grasp "
                                  "(the part was not under the fingers)")
    if snaps == 2:
        gripper.close()
        gripper.wait()
        _check_grip(ctx, name, "first snap")
        gripper.open()
        gripper.wait()
        arm.speed = TRANSIT_SPEED
        arm.rotate(90.0)
        arm.wait()
        gripper.close()
        gripper.wait()
        _check_grip(ctx, name, "second snap")
        gripper.open()
        gripper.wait()
        arm.rotate(-90.0)
        arm.wait()
    gripper.close()
    gripper.wait()
    _check_grip(ctx, name, "snap" if snaps < 2 else "grasp")
    _up(arm)
    if not gripper.holding:
        raise ModuleFailure(name, "the part slipped out of the fingers while lifting")
    return None


def _approach_dir(loc: Transform) -> tuple[float, float, float]:
    """The direction the hand withdraws in: its own z axis (up for a vertical grasp)."""
    a = loc.matrix[:3, 2]
    return (float(a[0]), float(a[1]), float(a[2]))


def _place(ctx, name: str, tool: Transform, max_stop: float | None = None) -> float:
    """Bring the held part to *tool* (force limited), let go; returns how high it was stopped."""
    arm, gripper, _ = _devices(ctx, name)
    a = _approach_dir(tool)
    side = abs(a[2]) < 0.5
    if side:
        _travel(arm, tool, a, BACK_OFF)
        _go(arm, tool.shift(*(BACK_OFF * v for v in a)).shift(0.0, 0.0, APPROACH), TRANSIT_SPEED)
        _go(arm, tool.shift(0.0, 0.0, APPROACH), TRANSIT_SPEED)
    else:
        _travel(arm, tool)
    # Where the support is, the module does not know (drop mode, docs/module-arguments.md):
    # it comes down at PUT_SPEED until the force-limited z axis is stopped.
    stopped = _descend(arm, tool, PUT_SPEED, None)
    if max_stop is not None and stopped > max_stop:
        _up(arm)
        raise ModuleFailure(name, f"the part was stopped {stopped:.1f} mm above its place: something is in the "
                                  "way, and released there it would topple")
    gripper.open()
    gripper.wait()
    if side:
        _go(arm, arm.here().shift(*(BACK_OFF * v for v in a)), TRANSIT_SPEED)
    _up(arm)
    return stopped


def _zmanip(ctx, table, g1, x1, y1, z1, g2, x2, y2, z2):
    arm, gripper, _ = _devices(ctx, "zmanip")
    if not gripper.holding:
        raise ModuleFailure("zmanip", "the hand is empty (the part is not in the hand)")
    c = ctx.cube
    put = _tool(ctx, table @ Transform.trans(float(x1) * c, float(y1) * c, float(z1) * c) @ g1)
    stopped = _place(ctx, "zmanip", put)
    if stopped > c / 2:
        raise ModuleFailure("zmanip", f"the part was stopped {stopped:.1f} mm above its place on the regrasp "
                                      "table (it is not in the orientation the planner expects)")
    get = _tool(ctx, table @ Transform.trans(float(x2) * c, float(y2) * c, float(z2) * c) @ g2)
    a = _approach_dir(get)
    if abs(a[2]) < 0.5:   # a side grasp: come in along the hand's axis
        _travel(arm, get, a, BACK_OFF)
        _go(arm, get.shift(*(BACK_OFF * v for v in a)), TRANSIT_SPEED)
        _go(arm, get, TOUCH_SPEED * 3)
    else:
        _travel(arm, get)
        stopped = _descend(arm, get)
        if stopped > 2.0:
            raise ModuleFailure("zmanip", f"the fingers landed on the part {stopped:.1f} mm above the regrasp "
                                          "(the part fell over on the regrasp table)")
    gripper.close()
    gripper.wait()
    _check_grip(ctx, "zmanip", "regrasp")
    _up(arm)
    if not gripper.holding:
        raise ModuleFailure("zmanip", "the part slipped out of the fingers after the regrasp")
    return None


def _zput(ctx, loc):
    arm, gripper, _ = _devices(ctx, "zput")
    if not isinstance(loc, Transform):
        raise ModuleFailure("zput", "loc is not a location")
    if not gripper.holding:
        raise ModuleFailure("zput", "the hand is empty")
    tool = _tool(ctx, loc)
    if abs(_approach_dir(tool)[2]) < 0.99:
        raise ModuleFailure("zput", "a put-down is vertical: loc must not pitch the wrist")
    # Where the put height is known (zjustz, or zpcalc's row.height), a part stopped well
    # above it has met something that should not be there: the force-limited z axis says so.
    _place(ctx, "zput", tool, ctx.cube / 3.0 if loc.position[2] > 0 else None)
    return None
