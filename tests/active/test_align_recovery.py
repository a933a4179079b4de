"""``align-blocks``' recoveries on chapter 6's cell (thesis §6.6, figure 6-6, §5.2), each with its condition
set up by the cell and checked before the recovery, and the outcome checked against the truth.

* neither camera sees two bottom edges of a block (both near square to the cameras, seen from high above):
  ``hand-with-block-rotate-to-parallel`` turns the held block to show two and goes on (seed 102);
* ``hand-move-above-approximate`` does not converge with the J made where the block was picked up:
  ``align-blocks`` calibrates again where the block is and servoes once more (seed 107).

The seeds are diagnosis seeds (0-999) on which the condition arises; nothing in the modules names them.
"""
from __future__ import annotations

import pytest

from sim.active_score import trial
from somass.context import Context
from somass.experiments import stack_two_blocks as st
from somass.modules.active.design import CAMERAS
from somass.modules.active.rotate_block import misalignment
from somass.registry import ModuleFailure, Ref

CELL = "plans/cells/active.toml"


def above_the_blocks(seed: int):
    """The stack's way up to align-blocks: the head looking down on the block in the hand over the other."""
    t = trial(CELL, seed)
    ctx = Context(t.devices)
    ctx.call("view-separate")
    ctx.call("view-facing")
    box: dict = {}
    ctx.call("choose-block", Ref("b", lambda: box["b"], lambda v: box.__setitem__("b", v)))
    ctx.call("pick", box["b"])
    ctx.call("view-closeup")
    ctx.call("head-vertical", st.RISE)
    return t, ctx


def yaw_between(w) -> float:
    held, other = w.held, next(n for n in ("b1", "b2") if n != w.held)
    return abs((w.part_pose(held).yaw - w.part_pose(other).yaw + 45.0) % 90.0 - 45.0)


def test_no_camera_seeing_two_bottom_edges_turns_the_held_block_to_show_them():
    t, ctx = above_the_blocks(102)
    servo = ctx.call("calibrate-with-block", None)
    ctx.call("hand-move-above-approximate", servo, True)
    servo = ctx.call("track-blocks", servo, None)
    for cam in CAMERAS:                         # the condition: no camera can read the misalignment
        with pytest.raises(ValueError, match="one bottom edge|no bottom edge"):
            misalignment(servo.held[cam].shape, servo.table[cam].shape)
    turns = servo.rotations
    ctx.call("hand-with-block-rotate-to-parallel", servo)
    assert servo.rotations >= turns + 2          # the turn to show the edges, then at least one correction
    assert yaw_between(t.cell.world) < 4.0


def test_a_servo_that_does_not_converge_is_calibrated_again_where_the_block_is():
    t, ctx = above_the_blocks(107)
    servo = ctx.call("calibrate-with-block", None)
    with pytest.raises(ModuleFailure, match="did not converge"):     # the condition, with the first J
        ctx.call("hand-move-above-approximate", servo, True)
    t, ctx = above_the_blocks(107)
    servo = ctx.call("align-blocks")
    assert sum("calibrate-with-block" in line for line in servo.log) == 2
    assert yaw_between(t.cell.world) < 4.0
