"""``track-blocks``: the block in the hand and the block on the table, followed in both cameras (thesis §6.8, §3.6.1).

The first look tells them apart as chapter 5 did: "the block in the hand is
the higher one in the image" (§5.4).  Every later look follows each of them
with the most similar shape near where it was (the held one near where the
last move should have taken it), through merges and splits (§6.8); a target
lost near where it was is searched for over the whole frame before the
module gives up (§3.6.1).
"""
from __future__ import annotations

from somass.modules.active.blocks import look
from somass.modules.active.design import CAMERAS, FAMILY
from somass.modules.active.state import BlockServo
from somass.modules.active.tracking import RADIUS, Track, follow
from somass.registry import ModuleFailure, behaviour, param


def _expect(expect, cam: str) -> tuple[float, float]:
    if expect is None:
        return (0.0, 0.0)
    i = CAMERAS.index(cam)
    return (float(expect[i]), float(expect[2 + i]))


@behaviour(
    "track-blocks",
    objective="Find the block in the hand and the block on the table in both cameras: the first time the "
              "higher and the lower shape, then each the most similar shape near where it was.",
    params=(param("servo", "value", doc="BlockServo, or None for the first look"),
            param("expect", "value", doc="the image change (x_L, x_R, y_L, y_R) the held block should have made, "
                                         "or None"),),
    assumptions=("the hand holds a block above the other, both in view of both cameras",
                 "each moved less than the tracking radius since the last look, or is found by a full-frame "
                 "search"),
    failures=("the two blocks are not seen apart in a camera at the first look", "lost a block in a camera"),
    knows=("threshold: the tracking radius",), senses=("stereo-cameras",), coupling="perception",
    section="§5.4, §6.8, §3.6.1", family=FAMILY, level="ground",
    returns="the BlockServo, its tracks updated",
)
def track_blocks(ctx, servo: BlockServo | None, expect=None) -> BlockServo:
    ctx.hand().wait()
    seen = look(ctx)
    if servo is None:
        held, table = {}, {}
        for cam in CAMERAS:
            found = seen[cam]
            if len(found) != 2:
                raise ModuleFailure("track-blocks", f"the {cam} camera sees {len(found)} shape(s), not the two "
                                                    "blocks apart")
            hi, lo = sorted(found, key=lambda s: s.centroid[1])
            held[cam], table[cam] = Track(hi), Track(lo)
        return BlockServo(held, table)
    servo.frames += len(CAMERAS)
    for cam in CAMERAS:
        for name, tracks, shift in (("held", servo.held, _expect(expect, cam)), ("table", servo.table, (0.0, 0.0))):
            t = follow(tracks[cam], seen[cam], RADIUS, shift) or follow(tracks[cam], seen[cam], None, shift)
            if t is None:
                raise ModuleFailure("track-blocks", f"lost the {name} block in the {cam} camera "
                                                    f"({len(seen[cam])} shape(s) in view)")
            tracks[cam] = t
    return servo
