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

The gap is first measured on the whole frame, down a strip across both
blocks; then the window follows the held block's bottom edge where the
descent should have taken it (J's vertical column gives pixels per unit of
m3), a third of the way down the window, and straddles the gap once it is
narrower than the window.  A gap read in the window counts only if it is
near what the descent should have left (else the window is off the gap: a
line of the grain is not a gap); each one read re-anchors the prediction.
The looks are spaced by the gap: while it is wide the next look waits until
the hand should have closed a share of it.  A descent stopped short by the
force-limited z has met the block below.  Our threshold is smaller than the thesis's 5 px: our side view is
closer to 2 px per mm than the thesis's (which we do not know), and the
goal is the thesis's result, a final gap under 1 mm.
"""
from __future__ import annotations

from somass.modules.active.design import FAMILY, RIGHT
from somass.modules.active.seeing import gap_band, gap_rows
from somass.modules.active.state import BlockServo
from somass.modules.stereo.devices import motor_arm
from somass.registry import ModuleFailure, behaviour, param

SLOW = 3.0              #: mm/s: the slow speed of mating (§6.9)
WINDOW = 40             #: pixels: the side of the tracking window (§6.9)
GAP_PX = 1.0            #: pixels: the gap is closed below this (the thesis's e; its 5 px, see the docstring)
#: How far below the held block's bottom the slow descent aims, as a share of the gap seen at its start (the
#: force-limited z stops it on contact anyway; the share leaves room for a gap misjudged by a third).
OVERSHOOT = 1.5
#: A gap read in the window counts only within this of the gap the descent should have left by now
#: (pixels, or this share of the first gap, whichever is more): the prediction is J's, good to some 20 %.
TRACK_PX = 6.0
TRACK_SHARE = 0.25
RATE_ERROR = 0.25       #: the share a seen rate may be off by (the hand's acceleration, the reading's noise)
MIN_RATE_PX = 3.0       #: pixels: the gap closed by this much since the first window read gives its rate
CONTACT = 0.5           #: m3 units: a descent that stopped this far short of where it was sent met the block below
MAX_FRAMES = 20000      #: window grabs before the module gives up
#: While the gap is wide the next look can wait: until the hand, at the slow speed, has closed this share of
#: the gap seen (in the image, through J's vertical column); near the threshold every window is looked at.
#: Looking at 400 Hz all the way down would cost minutes of computing for nothing.
LOOK_AHEAD = 0.3
#: The same before the rate has been seen (J's rate may be half the true one: a 0.3 look-ahead then
#: overshoots the gap in one sleep)
FIRST_LOOK_AHEAD = 0.1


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
    h, t = servo.held[RIGHT].shape, servo.table[RIGHT].shape
    strip = (int(round(0.5 * (max(h.bbox[0], t.bbox[0]) + min(h.bbox[0] + h.bbox[2], t.bbox[0] + t.bbox[2]))))
             - WINDOW // 2, 0, WINDOW, H)
    full = cam.grab(colour=True)
    servo.frames += 1
    first = gap_rows(full, strip)
    if first is None:
        raise ModuleFailure("mate-blocks", "the gap is not seen between the blocks in the right camera")
    # where the held block's bottom is, and how fast the gap closes in the image: J's vertical column (y_R)
    per_unit = abs(float(servo.cal.full[3, 2])) if servo.cal is not None else 1.0
    rate = SLOW * max(per_unit, 1e-6)                   # pixels per second
    depth = OVERSHOOT * max(first, 1.0) / max(per_unit, 1e-6) + 1.0
    bottom0 = h.bottom
    speed = arm.speed
    arm.speed = SLOW
    t0, f0 = ctx.cell.clock.now, servo.window_frames
    try:
        motors.wait()
        goal = motors.motors()[2] - depth
        motors.move_motors(0.0, 0.0, -depth)              # start, and sense while it moves (§6.7)
        ctx.log(f"mate-blocks: gap {first:.1f} px at the start, down {depth:.1f} m3 units at {SLOW:g} mm/s")
        anchor, anchor_t = first, t0                      # the last gap seen, and when
        g: float | None = None
        ref: tuple[float, float] | None = None            # the first gap read in the window, and when
        measured = False
        for _ in range(MAX_FRAMES):
            # the gap expected now: the last one seen less what the hand has come down since
            expect = max(0.0, anchor - rate * (ctx.cell.clock.now - anchor_t))
            low = bottom0 + (first - expect)               # the held block's bottom, expected
            top = low - WINDOW / 3.0 if expect > WINDOW / 3.0 else low + expect / 2.0 - WINDOW / 2.0
            win = (strip[0], int(min(max(round(top), 0), H - WINDOW)), WINDOW, WINDOW)
            img = cam.grab(window=win, colour=True)
            servo.window_frames += 1
            g = gap_band(img)
            # the closure predicted since the last gap read is as good as the rate: J's (up to some 2× off)
            # until the gap has been seen closing, then the one seen
            tol = max(TRACK_PX, TRACK_SHARE * first) + (RATE_ERROR if measured else 1.0) * (anchor - expect)
            if g is not None and abs(g - expect) > tol:
                ctx.log(f"mate-blocks: {g:.1f} px read, {expect:.1f} expected: not the gap")
                g = None          # not the gap the descent has been closing (the window is off it)
            if g is not None:
                anchor, anchor_t = g, ctx.cell.clock.now
                # the rate the gap closes at, as seen: J's vertical column is good to some 20 %, and a rate
                # too low keeps the looks far apart and the expectation high (a closed gap then is "not the
                # gap": diagnosis seeds 205-209 stopped by contact, the last looks reading 6 px)
                # (from the first gap read in the window: the frame's strip reads the gap its own way)
                if ref is None:
                    ref = (g, anchor_t)
                elif ref[0] - g >= MIN_RATE_PX and anchor_t > ref[1]:
                    rate = (ref[0] - g) / (anchor_t - ref[1])
                    measured = True
                if g < e:
                    ctx.call("hand-stop")
                    ctx.log(f"mate-blocks: the gap is {g:.2f} px: stopped")
                    return g
            ahead = g if g is not None else expect
            if ahead > 2.0 * e:
                share = LOOK_AHEAD if measured else FIRST_LOOK_AHEAD
                ctx.cell.clock.sleep(share * (ahead - e) / rate)
            if not motors.moving:     # stopped by what is below (the force-limited z), or at its goal
                if motors.motors()[2] > goal + CONTACT:
                    ctx.log(f"mate-blocks: stopped by contact {motors.motors()[2] - goal:.1f} units short")
                    return 0.0
                break
        ctx.call("hand-stop")
        raise ModuleFailure("mate-blocks", f"the gap did not close (still {g if g is not None else '?'} px "
                                           f"when the hand stopped)")
    finally:
        arm.speed = speed
        servo.mate_frames += servo.window_frames - f0
        servo.mate_time += ctx.cell.clock.now - t0
