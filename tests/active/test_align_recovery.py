"""``align-blocks``' recoveries on chapter 6's cell (thesis §6.6, figure 6-6, §5.2), each with its condition
set up by the cell and checked before the recovery, and the outcome checked against the truth.

* neither camera sees two bottom edges of a block (both near square to the cameras, seen from high above):
  ``hand-with-block-rotate-to-parallel`` turns the held block to show two and goes on (on drawn frames: on
  the cell the condition arises on its own, as on diagnosis seed 102, only mid-run);
* ``hand-move-above-approximate`` does not converge with the J made where the block was picked up:
  ``align-blocks`` calibrates again where the block is and servoes once more (seed 107).

The seeds are diagnosis seeds (0-999) on which the condition arises; nothing in the modules names them.
"""
from __future__ import annotations

from types import SimpleNamespace

import pytest

from sim.active_score import trial
from somass.context import Context
from somass.experiments import stack_two_blocks as st
from somass.modules.active.design import CAMERAS
from somass.modules.active.rotate_block import PARALLEL_TOL, _wrap90, hand_with_block_rotate_to_parallel, misalignment
from somass.modules.active.state import BlockServo
from somass.registry import ModuleFailure, Ref

from .test_attract import cube_bottom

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


class TurningCube:
    """Drawn frames of the two cubes from high above (k = 0.9, one bottom edge near square): the wrist's
    turns turn the held one's image by *sense* per degree.  ``track-blocks`` draws them; ``hand-rotate`` turns."""

    def __init__(self, held: float, table: float, sense: float = -1.0, k: float = 0.9):
        self.held, self.table, self.sense, self.k = held, table, sense, k
        self.turns: list[float] = []

    def hand(self):
        return SimpleNamespace(wait=lambda: None)

    def call(self, name, *args):
        if name == "hand-rotate":
            self.turns.append(float(args[0]))
            self.held += self.sense * float(args[0])
            return None
        assert name == "track-blocks"
        servo = args[0]
        for cam in CAMERAS:
            servo.held[cam] = SimpleNamespace(shape=cube_bottom(self.held, self.k, at=(200.0, 150.0)))
            servo.table[cam] = SimpleNamespace(shape=cube_bottom(self.table, self.k, at=(200.0, 350.0)))
        return servo


@pytest.mark.parametrize("held, table, sense", [(12.0, 5.0, 1.0), (12.0, 5.0, -1.0), (-8.0, 3.0, -1.0)])
def test_no_camera_seeing_two_bottom_edges_turns_the_held_block_to_show_them(held, table, sense):
    """Both blocks within 10° of square, seen from high (k = 0.9): each shows one bottom edge, nothing reads
    the misalignment (the condition is checked), so the module turns the held block to show two and then
    turns it parallel (diagnosis seed 102 failed so: 'only one bottom edge seen')."""
    world = TurningCube(held, table, sense)
    servo = world.call("track-blocks", BlockServo({}, {}))
    for cam in CAMERAS:
        with pytest.raises(ValueError, match="one bottom edge"):
            misalignment(servo.held[cam].shape, servo.table[cam].shape)
    hand_with_block_rotate_to_parallel(world, servo)
    assert world.turns[0] == pytest.approx(30.0) and len(world.turns) >= 2
    assert abs(_wrap90(world.held - world.table)) < PARALLEL_TOL + 0.5


def test_a_servo_that_does_not_converge_is_calibrated_again_where_the_block_is():
    t, ctx = above_the_blocks(107)
    servo = ctx.call("calibrate-with-block", None)
    with pytest.raises(ModuleFailure, match="did not converge"):     # the condition, with the first J
        ctx.call("hand-move-above-approximate", servo, True)
    t, ctx = above_the_blocks(107)
    servo = ctx.call("align-blocks")
    assert sum("calibrate-with-block" in line for line in servo.log) == 2
    assert [g for g in servo.goals if g[0] == "hand-move-above-approximate"]     # the second servo arrived
