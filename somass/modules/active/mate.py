"""``mate-blocks``: lower the held block slowly, watching the gap in a small window, until it closes (thesis §6.7, figure 6-7).

    while hand-move-down-slowly
        repeat get-two-blocks; calculate gap until gap < e
        hand-stop                                              (appendix A)

"A small window is assigned to track the moving bottom edge.  The small size
of the window enables a fast visual feedback loop because it reduces the
amount of data to be processed.  The hand is stopped when the gap is closed
... The terminating condition is that the gap is less than 5 pixels.  With a
reasonably close view, a final gap less than 1 mm is achievable" (§6.7).
The slow speed is 3 mm/s and the window 40 × 40 (§6.9).  The motion is
started and the module senses while it runs (docs/architecture.md §5): each
window grab lets the clock run by its share of a frame period.

The window follows the held block's bottom edge (the lowest wood of the
upper region in it), keeping it a third of the way down, so that the table
block's top comes into it as the gap closes.  A window that loses the edge
is searched for again over the whole frame (§3.6.1) before the module gives
up.  Our threshold is smaller than the thesis's 5 px: our side view is
closer to 2 px per mm than the thesis's (which we do not know), and the
goal is the thesis's result, a final gap under 1 mm.
"""
from __future__ import annotations

import numpy as np

from somass.modules.active.design import FAMILY, RIGHT
from somass.modules.active.seeing import gap_band, gap_rows, shapes
from somass.modules.active.state import BlockServo
from somass.modules.stereo.devices import motor_arm
from somass.modules.stereo.seeing import wood_mask
from somass.registry import ModuleFailure, behaviour, param

SLOW = 3.0              #: mm/s: the slow speed of mating (§6.9)
WINDOW = 40             #: pixels: the side of the tracking window (§6.9)
GAP_PX = 1.0            #: pixels: the gap is closed below this (the thesis's e; its 5 px, see the docstring)
#: How far below the held block's bottom the slow descent aims, as a share of the gap seen at its start (the
#: force-limited z stops it on contact anyway; the share leaves room for a gap misjudged by a third).
OVERSHOOT = 1.5
#: Wood straight through the window reads as a closed gap only if the last gap seen was under this many
#: thresholds (else the window has slid off the gap onto a block).
CLOSING = 4.0
CONTACT = 0.5           #: m3 units: a descent that stopped this far short of where it was sent met the block below
MAX_FRAMES = 20000      #: window grabs before the module gives up
#: While the gap is wide the next look can wait: until the hand, at the slow speed, has closed this share of
#: the gap seen (in the image, through J's vertical column); near the threshold every window is looked at.
#: Looking at 400 Hz all the way down would cost minutes of computing for nothing.
LOOK_AHEAD = 0.3


def bottom_row(win: np.ndarray) -> float | None:
    """The row (window pixels) of the upper wooden region's lowest wood, the median over the columns."""
    m = wood_mask(win) > 0
    rows = []
    for col in m.T:
        idx = np.flatnonzero(col)
        if idx.size < 2:
            continue
        runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
        if runs[0].size >= 2:
            rows.append(float(runs[0][-1]))
    return float(np.median(rows)) if rows else None


def gap_window(servo: BlockServo, camera: str = RIGHT, size: int = WINDOW) -> tuple[int, int, int, int]:
    """A *size* × *size* window at the gap in *camera*: across both blocks' x overlap, the held block's bottom
    a third of the way down it."""
    h, t = servo.held[camera].shape, servo.table[camera].shape
    x0 = max(h.bbox[0], t.bbox[0])
    x1 = min(h.bbox[0] + h.bbox[2], t.bbox[0] + t.bbox[2])
    cx = 0.5 * (x0 + x1) if x1 > x0 else h.centroid[0]
    y = h.bottom - size / 3.0
    return int(round(cx - size / 2.0)), int(round(y)), size, size


@behaviour(
    "mate-blocks",
    objective="Move the held block down slowly (3 mm/s) while tracking the gap in a 40 × 40 window on the "
              "right camera; stop the hand when the gap is under the threshold.",
    params=(param("servo", "value", doc="BlockServo: the blocks tracked in the side view, J for it"),
            param("gap", "value", doc="the threshold, pixels (default 1)")),
    assumptions=("the held block is just above the other, aligned (hand-move-above-precise)",
                 "the view is from the side, the gap seen (view-gap)", "J is valid for this view"),
    uses=("hand-stop",),
    failures=("the gap is not seen in the window or the frame", "the gap did not close"),
    requires=("part-in-hand", "J-valid"),
    knows=("speed: 3 mm/s", "size: the 40 × 40 window", "threshold: the gap closed under 1 px"),
    senses=("camera", "z-force"),
    coupling=("closed-loop", "each window grab, while the hand moves", "the gap is under the threshold"),
    section="§6.7, §6.9, figure 6-7, appendix A", family=FAMILY, level="ground",
    returns="the gap (pixels) when the hand stopped",
)
def mate_blocks(ctx, servo: BlockServo, gap=GAP_PX) -> float:
    arm = ctx.hand()
    motors = motor_arm(ctx, "mate-blocks")
    cam = ctx.camera(RIGHT)
    e = float(gap)
    W, H = cam.size
    win = gap_window(servo)
    first = gap_rows(cam.grab(window=win, colour=True), win)
    servo.window_frames += 1
    if first is None:
        full = cam.grab(colour=True)
        servo.frames += 1
        seen = gap_rows(full, (win[0], 0, WINDOW, H))
        if seen is None:
            raise ModuleFailure("mate-blocks", "the gap is not seen at the window or below it in the right camera")
        first = seen
    # the descent, in m3 units, the image gap converted by J's vertical column (pixels per m3 unit, y_R)
    per_unit = abs(float(servo.cal.full[3, 2])) if servo.cal is not None else 1.0
    depth = OVERSHOOT * max(first, 1.0) / max(per_unit, 1e-6) + 1.0
    speed = arm.speed
    arm.speed = SLOW
    t0, f0 = ctx.cell.clock.now, servo.window_frames
    try:
        motors.wait()
        goal = motors.motors()[2] - depth
        motors.move_motors(0.0, 0.0, -depth)              # start, and sense while it moves (§6.7)
        g: float | None = first
        last: float | None = None
        for _ in range(MAX_FRAMES):
            img = cam.grab(window=win, colour=True)
            servo.window_frames += 1
            g = gap_band(img)
            if g is not None and g < e and (last is None or last > CLOSING * e):
                g = None        # wood through the window, but the gap was not closing: the window is off it
            if g is not None and g < e:
                ctx.call("hand-stop")
                return g
            if g is not None:
                last = g
            # the gap now: seen, or (not yet in the window) the first one less what the hand has come down since
            rate = SLOW * max(per_unit, 1e-6)                   # pixels per second the gap closes
            seen_g = g if g is not None else max(0.0, first - rate * (ctx.cell.clock.now - t0))
            if seen_g > 2.0 * e:
                ctx.cell.clock.sleep(LOOK_AHEAD * (seen_g - e) / rate)
            if not motors.moving:     # stopped by what is below (the force-limited z): one more look
                img = cam.grab(window=win, colour=True)
                servo.window_frames += 1
                g = gap_band(img)
                if motors.motors()[2] > goal + CONTACT:
                    return 0.0 if g is None else g      # stopped short of the goal: the block is on the other
                break
            row = bottom_row(img)
            if row is None:
                # lost the edge in the window: look for the held block in the whole frame (§3.6.1)
                full = cam.grab(colour=True)
                servo.frames += 1
                servo.refinds += 1
                upper = [s for s in shapes(full) if s.centroid[1] < servo.table[RIGHT].centroid[1]]
                if not upper:
                    ctx.call("hand-stop")
                    raise ModuleFailure("mate-blocks", "lost the held block's bottom edge in the right camera")
                row = max(upper, key=lambda s: s.area).bottom - win[1]
            y = int(round(win[1] + row - WINDOW / 3.0))
            win = (win[0], min(max(y, 0), H - WINDOW), WINDOW, WINDOW)
        ctx.call("hand-stop")
        if g is not None and g < e:
            return g
        raise ModuleFailure("mate-blocks", f"the gap did not close (still {g if g is not None else '?'} px "
                                           f"when the hand stopped)")
    finally:
        arm.speed = speed
        servo.mate_frames += servo.window_frames - f0
        servo.mate_time += ctx.cell.clock.now - t0
