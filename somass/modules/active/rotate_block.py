"""``hand-with-block-rotate-to-parallel``: turn the held block until it lies parallel to the one below (thesis §6.6, figure 6-6).

"The two bottom edges are used in rotating a block in the hand to align it
with the block on the table.  Only one camera is needed because the task
has only 1 degree of freedom.  We choose the camera that can see the view
of the bottom edges most clearly.  The choice is based on the length of the
edge and its slope" (§6.6).

Comparing the image slopes alone would be wrong by as much as the two blocks'
views differ: the held block is higher, nearer the camera's height, so its
edges are foreshortened less, and equal slopes are not equal yaws (at 30°
down and 8 cm above, some 10°).  So each block's two visible bottom edges,
which are the images of two perpendicular horizontal directions, are
rectified by that block's own foreshortening: for an affine view of the
horizontal plane, (a, b) ↦ (a, k·b), the two edges e₁, e₂ satisfy
|e₁ × e₂| / (|e₁|² + |e₂|²) = k / (1 + k²), which gives k (≤ 1) and then the
block's yaw in the camera's horizontal frame, modulo 90° (a cube).  Where a
block shows only one bottom edge (a face square to the camera) the other
block's k is used.  The wrist's sense against the camera's (which way a turn
shows) is learnt from the first turn; each look corrects what is left.
"""
from __future__ import annotations

import math

import numpy as np

from somass.modules.active.design import CAMERAS, FAMILY, MIN_EDGE
from somass.modules.active.seeing import Shape, bottom_pair
from somass.modules.active.state import BlockServo
from somass.registry import ModuleFailure, behaviour, param

PARALLEL_TOL = 1.5       #: degrees (rectified): parallel enough (the thesis's stacking is good to a few degrees)
MAX_TURNS = 6            #: turns before the module gives up
FIRST_TURN_LIMIT = 30.0  #: degrees: the first turn, made before the wrist's sense is known, is at most this
#: A bottom edge shorter than this share of the block's longer one is foreshortened too far to rectify by.
SHORT_SHARE = 0.25
#: degrees: two "bottom edges" whose image lines are nearer parallel than this are one edge the outline's
#: polygon broke at its lowest point.  Perpendicular horizontal edges seen k-foreshortened meet in the image at
#: 2·atan(k) or more (53° at k = 0.5), so nothing real is merged; seed 108 (diagnosis) read a level edge
#: broken in two (-3.6° and 177°) as k ≈ 0 and a yaw of 42.6°, and turned six times without converging.
SPLIT_EDGE_DEG = 20.0
#: degrees: the least first turn, from which the wrist's sense is learnt.  The looks scatter by 3-5°
#: (diagnosis seed 110); a first turn of 2.3° read 2.5° the wrong way (seed 427), the sense was learnt
#: backwards and every later turn went away from parallel (placed 20.8° off).  Twice the largest scatter.
SENSE_TURN = 10.0
#: degrees: a turn made only so that the held block shows a second bottom edge, when neither block does.
SHOW_TURN = 30.0
#: degrees: after the last turn, readings that have crossed parallel (the turns damped) and lie within this
#: are as near as the looks can tell (twice the tolerance; the reading's scatter is 3-5°, diagnosis seed 110).
SETTLED_DEG = 2.0 * PARALLEL_TOL


def _wrap90(a: float) -> float:
    """*a* degrees reduced to (-45, 45]: a cube's faces repeat every 90°."""
    return -((-a + 45.0) % 90.0 - 45.0)


def _line(e) -> np.ndarray:
    d = np.asarray(e[1], float) - np.asarray(e[0], float)
    return -d if d[0] < 0 else d


def _line_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Degrees (0–90) between the lines along *a* and *b*."""
    c = abs(float(a @ b)) / max(float(np.hypot(*a) * np.hypot(*b)), 1e-9)
    return math.degrees(math.acos(min(1.0, c)))


def foreshortening(e1: np.ndarray, e2: np.ndarray) -> float:
    """k of the affine view (a, b) ↦ (a, k·b) in which *e1* and *e2* are images of perpendicular equal lengths."""
    cross = abs(float(e1[0] * e2[1] - e1[1] * e2[0]))
    r = cross / max(float(e1 @ e1 + e2 @ e2), 1e-9)
    r = min(r, 0.5)
    if r < 1e-6:
        return 0.0
    return (1.0 - math.sqrt(max(0.0, 1.0 - 4.0 * r * r))) / (2.0 * r)


def _steepness(line: np.ndarray) -> float:
    """Degrees (0–90) between the line along *line* and the image x axis."""
    return math.degrees(math.atan2(abs(float(line[1])), abs(float(line[0]))))


def rectified_yaw(shape: Shape, k_default: float | None = None,
                  steep: float | None = None) -> tuple[float, float]:
    """(yaw modulo 90° in the camera's horizontal frame, k) of a cube from its bottom edges (degrees).

    With *steep*, an edge steeper than *steep* degrees from the image x axis is not taken as a bottom edge
    when a more level one is seen (it may be a vertical edge leaning in perspective).
    Raises ValueError when the shape shows no usable bottom edge, or one and no *k_default* to rectify it by.
    """
    edges = [e for e in bottom_pair(shape) if float(np.hypot(*(e[1] - e[0]))) >= 2.0 * MIN_EDGE]
    if not edges:
        raise ValueError("no bottom edge seen")
    lines = [_line(e) for e in edges]
    if len(lines) > 1 and _line_angle(lines[0], lines[1]) < SPLIT_EDGE_DEG:
        lines = [lines[0] + lines[1] if float(lines[0] @ lines[1]) > 0 else lines[0] - lines[1]]
    if steep is not None and len(lines) > 1:
        level = [ln for ln in lines if _steepness(ln) <= steep]
        lines = level or lines
    e1 = lines[0]
    e2 = lines[1] if len(lines) > 1 and np.hypot(*lines[1]) >= SHORT_SHARE * np.hypot(*e1) else None
    if e2 is not None:
        k = foreshortening(e1, e2)
    elif k_default is not None:
        k = k_default
    else:
        raise ValueError("only one bottom edge seen")
    k = max(k, 0.05)
    yaws = [math.degrees(math.atan2(-e[1] / k, e[0])) for e in ([e1, e2] if e2 is not None else [e1])]
    # circular mean modulo 90°
    c = sum(math.cos(math.radians(4 * y)) for y in yaws)
    s = sum(math.sin(math.radians(4 * y)) for y in yaws)
    return _wrap90(math.degrees(math.atan2(s, c)) / 4.0), k


def misalignment(held: Shape, table: Shape, k_known: float | None = None) -> float:
    """Degrees (modulo 90, rectified) the held block is turned from the table block; ValueError if unseen.

    A block that shows one bottom edge is rectified by the other's k (the two are seen from nearly the
    same direction), or, when neither shows two, by *k_known* (a k this camera measured in an earlier look
    from the same view)."""
    return _wrap90(_yaws(held, table, k_known)[0])


def _yaws(held: Shape, table: Shape, k_known: float | None = None) -> tuple[float, float | None]:
    """(table yaw − held yaw, the k one of the blocks showed, or None) in degrees."""
    try:
        yt, kt = rectified_yaw(table)
        yh, _ = rectified_yaw(held, kt)
        return yt - yh, kt
    except ValueError:
        pass
    try:
        yh, kh = rectified_yaw(held)
        yt, _ = rectified_yaw(table, kh)
        return yt - yh, kh
    except ValueError:
        if k_known is None:
            raise
    yt, _ = rectified_yaw(table, k_known)
    yh, _ = rectified_yaw(held, k_known)
    return yt - yh, None


#: Degrees from the image x axis.  A held block seen nearly face on shows, at its lowest corner, its level
#: bottom edge and a vertical edge leaning 19-23° from the image vertical in perspective (diagnosis seeds
#: 203, 240: 71°, 67°, 71° from x), where its second bottom edge would be; taken as one, it makes k 0.1-0.45
#: too large and the reading 10-20° off.  The more level bottom edge is never steeper than 45° (k ≤ 1), so a
#: held-block edge steeper than this is not trusted: the block is read by its level edge and the k it showed
#: in earlier looks (turning about the vertical changes its yaw, not how it is seen).  Chosen between the
#: two (45° and the 67° seen), not fitted.
STEEP_DEG = 60.0


def _trusted(shape: Shape) -> tuple[float, float] | None:
    """(yaw, k) from two bottom edges neither of which is steeper than :data:`STEEP_DEG`, or None."""
    try:
        return rectified_yaw(shape, None, STEEP_DEG)
    except ValueError:
        return None


def loop_yaws(held: Shape, table: Shape, k_known: float | None, held_ks: list[float],
              table_ks: list[float] | None = None,
              other: tuple[Shape, Shape] | None = None) -> tuple[float, float | None]:
    """(table yaw − held yaw, a k seen) for one look of the turning loop; *held_ks*, *table_ks* gather each
    block's k in this camera over the looks.

    As :func:`misalignment`'s reading, except that an edge steeper than :data:`STEEP_DEG` is not a bottom edge
    when a more level one is seen, and a block that shows no two trusted edges is read by its level edge,
    rectified by its own k: the median of what it showed in earlier looks (turning about the vertical changes
    a block's yaw, not how it is seen), else what it shows now in the *other* camera (held, table there: the
    cameras are side by side, they see it from nearly the same height), else the other block's (seen from
    another height: the held block's k is some 0.3 smaller than the table block's, diagnosis seeds 203, 305),
    else *k_known*.  With no k from anywhere the block's two edges are taken as they are.
    """
    table_ks = [] if table_ks is None else table_ks
    got = {"held": _trusted(held), "table": _trusted(table)}
    if got["held"] is not None:
        held_ks.append(got["held"][1])
    if got["table"] is not None:
        table_ks.append(got["table"][1])
    there = {"held": _trusted(other[0]), "table": _trusted(other[1])} if other is not None else {}

    def k_for(name: str, mine: list[float], theirs: list[float]) -> float | None:
        if mine:
            return float(np.median(mine))
        if name == "table":
            # the table block's two edges, one steep: their k, though its yaw is read by the level edge alone
            # (diagnosis seed 316: the k of the other camera's view or of the held block read it 17° off)
            try:
                k_pair = rectified_yaw(table)[1]
            except ValueError:
                pass
            else:
                mine.append(k_pair)      # what the table block showed: the held block may borrow it
                return k_pair
        seen_there = there.get(name)
        if seen_there is not None:
            return seen_there[1]
        if theirs:
            return float(np.median(theirs))
        return k_known

    def yaw(name: str, shape: Shape, mine: list[float], theirs: list[float]) -> float:
        trusted = got[name]
        if trusted is not None:
            return trusted[0]
        k = k_for(name, mine, theirs)
        if k is None:
            y, k_seen = rectified_yaw(shape)
            mine.append(k_seen)
            return y
        return rectified_yaw(shape, k, STEEP_DEG)[0]

    try:
        yh = yaw("held", held, held_ks, table_ks)
        yt = yaw("table", table, table_ks, held_ks)
    except ValueError:
        # the held block shows one edge and nothing yet to rectify it by: the table block's two edges, steep or
        # not, give the k (diagnosis seeds 311, 320: 'only one bottom edge seen' otherwise)
        yt = yaw("table", table, table_ks, held_ks)
        yh = yaw("held", held, held_ks, table_ks)
    kt = got["table"][1] if got["table"] is not None else None
    kh = got["held"][1] if got["held"] is not None else None
    return yt - yh, kt if kt is not None else kh


def robust_misalignment(looks, turned: float, sense: float) -> float:
    """The misalignment now (degrees), the median over every look of what it read less the turns made since.

    The wrist's turns are good to a fraction of a degree, a look is not: a held block seen nearly face on
    shows a vertical edge (leaning some 18° in perspective near the image edge) where its second bottom edge
    would be, and one look in three or four reads 10-20° off (diagnosis seed 203: readings off by +6, +5,
    +15, +5, +5, +2, +19° against the truth).  Each look, carried forward by the turns made after it
    (``sense``: image degrees per wrist degree, ±1), is an estimate of the misalignment now; their median
    outvotes a wild one once there are three.  *looks* are (reading, wrist degrees turned when read).
    """
    if not looks:
        raise ValueError("no look")
    last = looks[-1][0]
    now = [last + _wrap90(d - sense * (turned - t) - last) for d, t in looks]
    return float(np.median(now))


def _showing_turn(held: Shape, ks: list[float], sense: float) -> float:
    """The wrist turn (degrees) that brings the held block to 45° from square to the camera, where it shows
    both bottom edges alike: from its yaw in the camera read by its level edge (rectified by *ks*' median,
    else 0.5) and the wrist's sense (*sense*: image misalignment per wrist degree; the held block's own image
    yaw turns by −sense).  A fixed turn either way left it 27.6° from square, one edge still (seed 203)."""
    k = float(np.median(ks)) if ks else 0.5
    try:
        yh = rectified_yaw(held, k, STEEP_DEG)[0]
    except ValueError:
        return SHOW_TURN
    return (math.copysign(45.0, yh) - yh) / -sense


def well_posed(looks: list[tuple[float, float, int]]) -> list[tuple[float, float]]:
    """The looks to estimate by: (reading, wrist degrees turned when read) of those whose view was best posed.

    A look's quality is how many of the two blocks showed two trusted bottom edges in it (§6.6: "the camera
    that can see the view of the bottom edges most clearly").  A block read by its one level edge is read
    through a k taken from elsewhere, and its edge's slope, divided by that k, carries the perspective the
    affine view leaves out: the held block rotated 150-170 mm above the table block is seen shallowly (k
    about 0.4), and there one-edge looks read 9-10° off while its two-edge looks, a few degrees of turn
    away, read within 1° (diagnosis seed 203: -7.9, -7.8, -6.1, -6.5° against the truth's -8.2, -6.8,
    -6.9, -5.7°; the one-edge looks +4.7, +4.6° against -5.5°; it failed 'not parallel after 6 turns'
    chasing both).  The wrist's turns carry a well-posed look forward to any pose (the median of
    :func:`robust_misalignment`), so the ill-posed ones are not read at all once a better one exists.
    """
    best = max(q for _, _, q in looks)
    return [(d, t) for d, t, q in looks if q == best]


def _clearest(servo: BlockServo) -> str:
    """The camera that sees the table block's bottom edges most clearly: the longer of its two shorter edges."""
    def score(cam: str) -> float:
        ls = [float(np.hypot(*(e[1] - e[0]))) for e in bottom_pair(servo.table[cam].shape)]
        return min(ls[:2]) if len(ls) >= 2 else 0.0
    return max(CAMERAS, key=score)


#: m3 units (mm on the RTX's zed): the most the held block is lowered to be turned.  It is held 130-170 mm
#: above the table block's top (pick's lift, then the servo above it from the raised head): lowered by this
#: it is still 50-90 mm clear of it.  Not fitted: chosen to leave a block as far off across as the
#: approximate servo leaves it (up to ~30 mm, diagnosis seed 203) well clear above.
LOWER = 80.0
#: The image gap left between the held block's bottom and the table block's top, as a share of the table
#: block's image height, when lowering: the two must stay apart in both cameras to be tracked and read
#: (diagnosis seed 203: lowered 80 mm, 154 px by J where the gap was 134 px, the left camera saw one shape).
#: Not fitted: half a block.
KEEP_APART = 0.5
MIN_LOWER = 20.0        #: m3 units: a lowering smaller than this changes the view too little to make


def _lowering(servo: BlockServo) -> float:
    """How far (m3 units) the held block can come down and stay apart from the table block in both cameras,
    by J's vertical column (image y per m3 unit) and the image gap now; at most :data:`LOWER`."""
    assert servo.cal is not None
    room = LOWER
    for i, cam in enumerate(CAMERAS):
        per_unit = abs(float(servo.cal.full[2 + i, 2]))
        h, t = servo.held[cam].shape, servo.table[cam].shape
        gap = t.top - h.bottom - KEEP_APART * (t.bottom - t.top)
        room = min(room, max(gap, 0.0) / max(per_unit, 1e-6))
    return room


def _apart(servo: BlockServo) -> bool:
    return all(servo.held[c].shape is not servo.table[c].shape
               and servo.held[c].shape.bottom < servo.table[c].shape.top for c in CAMERAS)


def _see_well(ctx, servo: BlockServo) -> float:
    """Lower the held block towards the table block before reading (§6.5: a view that cannot tell is
    changed, not read; §6.6 compares the two blocks' bottom edges in one camera, which is well posed when
    both are seen from nearly the same direction).  Held high above the table block, nearer the head's
    height, it is seen shallowly (k 0.31-0.40 against the table block's 0.71-0.79): a face within some 30°
    of square shows one bottom edge, read through the table block's k 10-15° off (diagnosis seed 320:
    'not parallel after 6 turns'), and even its two edges, at k 0.33, read 5-7° off (seed 427, both blocks
    near 40° to the camera).  Lowered, its k is some 0.5-0.6 (seeds 320, 427).  It comes down only as far
    as keeps the two apart in both images (:func:`_lowering`), and goes back up if they are not.  Without J
    (nothing to say where the held block's image will go) it is read where it is.  Returns the m3 lowered."""
    if servo.cal is None or not all(c in servo.held and c in servo.table for c in CAMERAS):
        return 0.0
    dz = _lowering(servo)
    if dz < MIN_LOWER:
        return 0.0
    _raise(ctx, servo, -dz)
    if _apart(servo):
        return dz
    _raise(ctx, servo, dz)
    return 0.0


def _raise(ctx, servo: BlockServo, dz: float) -> None:
    """Move the held block up by *dz* m3 units (down if negative) and track both blocks where J expects them."""
    move = np.array([0.0, 0.0, dz])
    ctx.call("hand-move-motors", *move)
    servo.moves += 1
    ctx.call("track-blocks", servo, servo.cal.full @ move if servo.cal is not None else None)


@behaviour(
    "hand-with-block-rotate-to-parallel",
    objective="Rotate the hand until the block in it is parallel to the block on the table: the two blocks' "
              "bottom edges, rectified, on the camera that sees them best.",
    params=(param("servo", "value", doc="BlockServo (the two blocks tracked)"),),
    assumptions=("the held block is above the other, both seen apart from above (view-closeup, head-vertical)",
                 "the wrist turns the held block about the vertical", "the blocks are cubes"),
    uses=("track-blocks", "hand-rotate", "hand-move-motors"),
    failures=("no bottom edge of a block seen", "the turn does not show", "not parallel after 6 turns"),
    requires=("part-in-hand",),
    knows=("threshold: parallel within 1.5°",
           "height: lowered up to 80 mm while turning (the two kept apart by half a block), then back up"), senses=("camera",),
    coupling=("closed-loop", "each turn (look and turn)", "the bottom edges are parallel"),
    section="§6.6, figure 6-6, appendix A", family=FAMILY, level="ground",
    returns="the rotation made in all (degrees)",
)
def hand_with_block_rotate_to_parallel(ctx, servo: BlockServo) -> float:
    servo = ctx.call("track-blocks", servo, None)
    lowered = _see_well(ctx, servo)
    total = _turn_parallel(ctx, servo)
    if lowered:
        # back up where it was: the side view (view-gap) is found with the held block well above the other
        # (diagnosis seed 424: left 46 mm above it, 14 mm across, the raised head saw the two merged)
        _raise(ctx, servo, lowered)
    return total


def _turn_parallel(ctx, servo: BlockServo) -> float:
    arm = ctx.hand()
    cam = _clearest(servo)
    total = 0.0
    try:
        misalignment(servo.held[cam].shape, servo.table[cam].shape)
    except ValueError:
        other = next(c for c in CAMERAS if c != cam)      # the other camera may see both bottom edges
        try:
            misalignment(servo.held[other].shape, servo.table[other].shape)
            cam = other
        except ValueError:
            # Neither camera sees a block's two bottom edges (both turned near square to the cameras, seen from
            # high: seed 102, diagnosis).  Turn the held block so that it shows two: its k then rectifies both.
            ctx.call("hand-rotate", SHOW_TURN)
            arm.wait()
            servo.rotations += 1
            total += SHOW_TURN
            servo = ctx.call("track-blocks", servo, None)
            cam = _clearest(servo)
    sense = 1.0           # image yaw per wrist degree: learnt from the first turn
    k_known: float | None = None
    held_ks: list[float] = []
    table_ks: list[float] = []

    quality = 0                  # of the last look: how many of its two blocks showed two trusted edges
    held_ok = False              # whether the held block did

    def read() -> float:
        nonlocal k_known, quality, held_ok
        held_ok = _trusted(servo.held[cam].shape) is not None
        quality = int(held_ok) + int(_trusted(servo.table[cam].shape) is not None)
        try:
            o = next(c for c in CAMERAS if c != cam)
            d, k = loop_yaws(servo.held[cam].shape, servo.table[cam].shape, k_known, held_ks, table_ks,
                             (servo.held[o].shape, servo.table[o].shape) if o in servo.held and o in servo.table
                             else None)
        except ValueError as exc:
            raise ModuleFailure("hand-with-block-rotate-to-parallel", f"in the {cam} camera: {exc}") from None
        k_known = k if k is not None else k_known
        return _wrap90(d)

    d = read()
    est = 0.0
    last: float | None = None
    gain = 1.0
    looks: list[tuple[float, float, int]] = []    # (reading, wrist turned in this loop when read, quality)
    turned = 0.0
    probed = False
    for turn in range(MAX_TURNS + 1):
        looks.append((d, turned, quality))
        est = robust_misalignment(well_posed(looks), turned, sense)
        # An ill-posed look (a worse view than the best so far) does not veto parallel, and one that disagrees
        # with the estimate is checked once by a turn that shows the held block well (a look both ways), then
        # outvoted.  Parallel is not concluded from looks none of which saw the held block's two edges
        # without that turn either (diagnosis seed 203 lowered: one look, its one edge, read 15.8° off).
        ill = quality < max(q for _, _, q in looks)
        disagrees = abs(_wrap90(d - est)) > SETTLED_DEG
        near = abs(est) < PARALLEL_TOL and (abs(d) < SETTLED_DEG or ill)
        if near and (held_ok or probed):
            return total            # parallel, and the last look does not say otherwise
        if turn == MAX_TURNS:
            if len(looks) >= 3 and abs(est) < SETTLED_DEG:
                return total        # the readings scatter about parallel: as near as the looks can tell
            break
        if not probed and turn < MAX_TURNS - 1 and ((ill and disagrees and turn > 0) or (near and not held_ok)):
            probed, last, gain = True, None, 1.0
            a = _showing_turn(servo.held[cam].shape, held_ks or table_ks, sense)
        else:
            if last is not None and est * last < 0:
                gain = max(0.5, 0.7 * gain)    # overshot: the readings scatter by a few degrees (seed 110)
            last = est
            a = gain * est / sense
        if turn == 0:
            a = max(-FIRST_TURN_LIMIT, min(FIRST_TURN_LIMIT, a))
            if abs(a) < SENSE_TURN:
                a = math.copysign(SENSE_TURN, a)    # big enough to show its sense through the looks' scatter
        ctx.call("hand-rotate", a)
        arm.wait()
        servo.rotations += 1
        total += a
        turned += a
        servo = ctx.call("track-blocks", servo, None)
        d_before, d = d, read()
        if turn == 0:
            seen = _wrap90(d_before - d)
            if abs(seen) < 0.2 * abs(a):
                raise ModuleFailure("hand-with-block-rotate-to-parallel", f"a turn of {a:.0f}° showed "
                                                                           f"{seen:.1f}° in the {cam} camera")
            sense = math.copysign(1.0, seen / a)
    raise ModuleFailure("hand-with-block-rotate-to-parallel", f"not parallel after {MAX_TURNS} turns "
                                                               f"({est:.1f}° in the {cam} camera, the median "
                                                               f"of {len(looks)} looks; the last read {d:.1f}°)")
