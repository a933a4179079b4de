"""Chapter 5's modules on the stereo cell: convergence from seeded starts and named failures (thesis §5, §7.4)."""
from __future__ import annotations

import random

import numpy as np
import pytest

from sim.cell import build
from sim.score import score_stack
from somass.context import Context
from somass.modules.stereo.blocks import match
from somass.modules.stereo.views import BlockHandle, StereoServo
from somass.registry import ModuleFailure, Ref

CELL = "plans/cells/stereo.toml"


def blocks(ctx):
    box = {}
    refs = [Ref(n, lambda n=n: box[n], lambda v, n=n: box.__setitem__(n, v)) for n in ("b1", "b2", "b3")]
    ctx.call("get-three-blocks-stereo", *refs)
    return box


class _Seen:
    def __init__(self, x, y=0.0):
        self.centroid = (x, y)


def test_blocks_are_matched_left_to_right_between_cameras():
    left = [_Seen(300), _Seen(100), _Seen(200)]
    right = [_Seen(90), _Seen(310), _Seen(220)]
    assert [(a.centroid[0], b.centroid[0]) for a, b in match(left, right)] == [(100, 90), (200, 220), (300, 310)]


def test_a_block_missing_from_one_camera_is_named():
    with pytest.raises(ModuleFailure, match="get-three-blocks-stereo: saw 2 block.s. in the right camera"):
        match([_Seen(1), _Seen(2), _Seen(3)], [_Seen(1), _Seen(2)])


def test_the_handles_are_the_blocks_left_to_right_in_both_images():
    c = build(CELL, 3)
    box = blocks(Context(c.devices))
    # the cameras look from +y, so image left is world +x: b1 is the block of largest x
    xs = {n: c.world.parts[n].x for n in ("b1", "b2", "b3")}
    truth = sorted(xs, key=lambda n: -xs[n])
    assert [box[k].index for k in ("b1", "b2", "b3")] == [1, 2, 3]
    order = sorted(("b1", "b2", "b3"), key=lambda k: box[k].seen["left"][0])
    assert order == ["b1", "b2", "b3"] and truth == ["b1", "b2", "b3"]


@pytest.mark.parametrize("seed, block", [(3, "b1"), (7, "b3"), (12, "b2")])
def test_pick_converges_and_grasps_within_a_few_mm(seed, block):
    c = build(CELL, seed)
    ctx = Context(c.devices)
    box = blocks(ctx)
    w = c.world
    p = w.parts[block]
    closes = []
    grip = c.devices.gripper
    real_close = grip.close

    def close():                                # the truth at the grasp, for the test only
        closes.append((np.asarray(w.hand_pose.position), w.hand_pose.yaw, p.x, p.y, p.yaw))
        real_close()
    grip.close = close
    servo = ctx.call("pick", box[block])
    assert w.held == block and isinstance(servo, StereoServo)
    hand, yaw, bx, by, byaw = closes[-1]
    assert np.hypot(hand[0] - bx, hand[1] - by) < 3.0
    assert abs((yaw - byaw + 45.0) % 90.0 - 45.0) < 5.0
    assert servo.moves <= 16


def test_a_handle_on_nothing_is_named():
    c = build(CELL, 3)
    ctx = Context(c.devices)
    ghost = BlockHandle(9, {"left": (5.0, 5.0), "right": (5.0, 5.0)})
    with pytest.raises(ModuleFailure, match="find-block-stereo: block 9 is not seen in the left camera"):
        ctx.call("pick", ghost)


def test_pick_refuses_a_location_for_a_handle():
    c = build(CELL, 3, cameras=False)
    with pytest.raises(ModuleFailure, match="pick: .* is not a block handle"):
        Context(c.devices).call("pick", c.locations["place"])


#: Seeds 3 and 21 were the development seeds; the rest a seeded draw from 0-999, fixed before any run:
#: ``sorted(random.Random(20261220).sample(range(1000), 4))``.
SAMPLE = [3, 21, *sorted(random.Random(20261220).sample(range(1000), 4))]


@pytest.mark.parametrize("seed", SAMPLE)
def test_stack_blocks_builds_a_stack_that_scores_verified(seed):
    c = build(CELL, seed)
    ctx = Context(c.devices)
    ctx.call("stack-blocks", c.locations["place"], c.locations["view"])
    s = score_stack(c.world, ("b1", "b2", "b3"), 40.0)
    assert s.verified, s.reasons
    assert all(ps.position_error < 10.0 and ps.yaw_error < 10.0 for ps in s.parts.values())
