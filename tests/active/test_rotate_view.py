"""``hand-with-block-rotate-to-parallel`` changes an ill-posed view before reading it (thesis §6.5, §6.6).

* on the cell (diagnosis seeds 320, 427): the held block, 130-170 mm above the table block, is seen
  shallowly (its k well under the table block's: the condition, checked); the module lowers it while the
  two stay apart in both images, turns it there, and puts it back up: the yaw afterwards within 3°, the held
  block's height back within 2 mm, and the lowered view's k larger (it read 20.8° off on 427, 'not
  parallel after 6 turns' on 320, at fdb0126);
* on drawn frames: a first misalignment smaller than the looks' scatter is turned by at least
  :data:`SENSE_TURN` (the wrist's sense is learnt from it; seed 427 learnt it backwards from 2.3°);
* how far it may come down: J's vertical column and the image gap, half a table block's image kept.

The seeds are diagnosis seeds (0-999) on which the condition arises; nothing in the modules names them.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import somass.modules.active.rotate_block as rb
from somass.modules.active.design import CAMERAS
from somass.modules.active.rotate_block import (KEEP_APART, LOWER, PARALLEL_TOL, SENSE_TURN, _lowering, _wrap90,
                                                hand_with_block_rotate_to_parallel)
from somass.modules.active.state import BlockServo

from .test_align_recovery import TurningCube, above_the_blocks, yaw_between


@pytest.mark.parametrize("seed", [320, 427])
def test_a_block_seen_shallowly_is_lowered_to_be_turned_and_put_back(seed, monkeypatch):
    t, ctx = above_the_blocks(seed)
    w = t.cell.world
    seen: dict[str, list[float]] = {"before": [], "lowered": []}
    heights: list[float] = []

    def recording(key, module):
        """*module* (rb's), wrapped to note each block's k and the held block's height as it is called."""
        def wrapped(ctx_, servo):
            for cam in CAMERAS:
                for name in ("held", "table"):
                    try:
                        seen[key].append((name, rb.rectified_yaw(getattr(servo, name)[cam].shape)[1]))
                    except ValueError:
                        pass
            heights.append(float(w.part_pose(w.held).position[2]))
            return module(ctx_, servo)
        return wrapped

    monkeypatch.setattr(rb, "_turn_parallel", recording("lowered", rb._turn_parallel))
    monkeypatch.setattr(rb, "_see_well", recording("before", rb._see_well))
    ctx.call("align-blocks")
    k_held = [k for n, k in seen["before"] if n == "held"]
    k_table = [k for n, k in seen["before"] if n == "table"]
    # the condition: seen shallowly (its k well under the table block's) or not two edges of it at all
    assert k_table and (not k_held or max(k_held) < 0.6 * min(k_table))
    k_low = [k for n, k in seen["lowered"] if n == "held"]
    assert k_low and min(k_low) > (max(k_held) + 0.1 if k_held else 0.45)    # the view changed
    assert heights[0] - heights[1] > 20.0                                    # it was lowered ...
    assert abs(float(w.part_pose(w.held).position[2]) - heights[0]) < 2.0    # ... and put back
    assert yaw_between(w) < 3.0


def test_a_small_first_misalignment_is_turned_by_enough_to_show_the_wrists_sense():
    world = TurningCube(32.0, 30.0, sense=-1.0, k=0.6)        # two edges each, 2° apart: over the tolerance
    hand_with_block_rotate_to_parallel(world, BlockServo({}, {}))
    assert abs(world.turns[0]) == pytest.approx(SENSE_TURN)
    assert abs(_wrap90(world.held - world.table)) < PARALLEL_TOL + 0.5


def box(top: float, bottom: float):
    return SimpleNamespace(shape=SimpleNamespace(top=top, bottom=bottom))


@pytest.mark.parametrize("gap_left, gap_right, per_unit, want", [
    (300.0, 300.0, 2.0, LOWER),                                  # room to spare: the most
    (134.0, 200.0, 1.93, (134.0 - KEEP_APART * 90.0) / 1.93),    # seed 203's left camera: less than LOWER
    (30.0, 200.0, 2.0, 0.0),                                     # already closer than half a block
])
def test_the_lowering_keeps_half_a_block_between_the_two_images(gap_left, gap_right, per_unit, want):
    full = np.zeros((4, 3))
    full[2, 2] = full[3, 2] = -per_unit
    servo = BlockServo({"left": box(0.0, 100.0), "right": box(0.0, 100.0)},
                       {"left": box(100.0 + gap_left, 190.0 + gap_left),
                        "right": box(100.0 + gap_right, 190.0 + gap_right)},
                       cal=SimpleNamespace(full=full))
    assert _lowering(servo) == pytest.approx(want)
