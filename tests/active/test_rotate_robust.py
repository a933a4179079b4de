"""``hand-with-block-rotate-to-parallel`` outvotes a wild look (thesis §6.6, figure 6-6).

A held block seen nearly face on shows a vertical edge where its second bottom edge would be, and that look
reads the misalignment 10-20° off (diagnosis seed 203: six turns chasing such looks, 'not parallel after 6
turns').  The wrist's turns are good, so each look carried forward by the turns made since estimates the
misalignment now, and the module turns by their median.

* the median itself, as a table;
* on drawn frames, a look in three misread by 18°: the module still ends parallel;
* a steep edge at the held block's lowest corner (a vertical edge leaning in perspective) not read as a
  bottom edge when the block's k is known from an earlier look;
* on the cell (seed 300), the condition (the table block's pair includes a steep edge) checked, and the
  yaw afterwards within the scoring's tolerance.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import somass.modules.active.rotate_block as rb
from somass.modules.active.design import CAMERAS
from somass.modules.active.rotate_block import (PARALLEL_TOL, _wrap90, hand_with_block_rotate_to_parallel,
                                                robust_misalignment)
from somass.modules.active.seeing import Shape
from somass.modules.active.state import BlockServo

from .test_align_recovery import TurningCube, above_the_blocks, yaw_between
from .test_attract import cube_bottom


@pytest.mark.parametrize("looks, turned, sense, want", [
    ([(10.0, 0.0)], 0.0, 1.0, 10.0),                                  # one look: what it read
    ([(10.0, 0.0)], 10.0, 1.0, 0.0),                                  # turned by it since: nothing left
    ([(10.0, 0.0), (1.0, 9.0), (20.0, 9.5)], 9.5, 1.0, 0.5),          # the third look is wild: outvoted
    ([(-8.0, 0.0), (0.5, 8.0), (2.0, 8.0)], 8.0, -1.0, 0.5),          # the wrist turns the image the other way
    ([(44.0, 0.0), (-44.0, 0.0), (44.5, 0.0)], 0.0, 1.0, 44.5),       # -44° is 46° (a cube repeats every 90°)
])
def test_the_misalignment_now_is_the_median_of_the_looks_carried_forward(looks, turned, sense, want):
    assert robust_misalignment(looks, turned, sense) == pytest.approx(want, abs=1e-9)


class MisreadingCube(TurningCube):
    """TurningCube whose looks 2, 5, 8 … of the held block is drawn *wild* degrees off its true yaw.

    A wild look is drawn as what it was on the cell: the held block showing one bottom edge (a face near
    square to the camera, its vertical edge or its perspective misread, diagnosis seed 203), its level edge
    *wild* degrees off.  Such a look is ill-posed (no two trusted bottom edges): the module estimates by the
    well-posed ones, and checks a disagreeing ill-posed one by a turn that shows the block well.
    """

    def __init__(self, held: float, table: float, sense: float, k: float, wild: float):
        super().__init__(held, table, sense, k)
        self.wild, self.looks = wild, 0

    def call(self, name, *args):
        if name != "track-blocks":
            return super().call(name, *args)
        servo = args[0]
        self.looks += 1
        wild = self.looks % 3 == 2                           # the first look after a turn
        for cam in CAMERAS:
            servo.held[cam] = (one_edge(self.held + self.wild, self.k, (200.0, 150.0)) if wild
                               else rb_shape(self.held, self.k, (200.0, 150.0)))
            servo.table[cam] = rb_shape(self.table, self.k, (200.0, 350.0))
        return servo


def one_edge(yaw: float, k: float, at, side: float = 60.0):
    """A held block read by one level bottom edge at rectified *yaw* (its second one hidden), face on."""
    from types import SimpleNamespace
    y = _wrap90(yaw)
    u = np.array([math.cos(math.radians(y)), -k * math.sin(math.radians(y))]) * side
    low = np.array(at)
    if u[1] > 0:
        u = -u
    up = np.array([0.0, -side])
    poly = np.array([low, low + u, low + u + up, low + up])
    cx, cy = poly.mean(axis=0)
    return SimpleNamespace(shape=Shape((float(cx), float(cy)), 1000.0, (0, 0, 1, 1), poly, (1.0, 1.0, 0.0)))


def rb_shape(yaw: float, k: float, at):
    from types import SimpleNamespace
    return SimpleNamespace(shape=cube_bottom(yaw, k, at=at))


@pytest.mark.parametrize("held, table, sense, wild", [(30.0, 5.0, 1.0, 18.0), (30.0, 5.0, -1.0, -18.0),
                                                      (-10.0, 12.0, -1.0, 15.0)])
def test_a_wild_look_in_three_does_not_keep_the_block_from_parallel(held, table, sense, wild):
    world = MisreadingCube(held, table, sense, 0.6, wild)
    hand_with_block_rotate_to_parallel(world, BlockServo({}, {}))
    assert world.looks >= 3                                   # a wild look was among them
    assert abs(_wrap90(world.held - world.table)) < 2.0 * PARALLEL_TOL


class SquareMisreadingCube(TurningCube):
    """TurningCube whose held block, whenever it is within *square* degrees of square to the camera, shows one
    bottom edge read *wild* degrees off: the systematic misread of the cell's one-edge looks (diagnosis seed
    203: the held block seen shallowly, k about 0.4, its one-edge looks 9-10° off, its two-edge ones within
    1°; a median of all looks chased both and failed 'not parallel after 6 turns')."""

    def __init__(self, held: float, table: float, sense: float, k: float, wild: float, square: float):
        super().__init__(held, table, sense, k)
        self.wild, self.square, self.looks = wild, square, 0

    def call(self, name, *args):
        if name != "track-blocks":
            return super().call(name, *args)
        servo = args[0]
        self.looks += 1
        for cam in CAMERAS:
            servo.held[cam] = (one_edge(self.held + self.wild, self.k, (200.0, 150.0))
                               if abs(_wrap90(self.held)) < self.square
                               else rb_shape(self.held, self.k, (200.0, 350.0 - 200.0)))
            servo.table[cam] = rb_shape(self.table, self.k, (200.0, 350.0))
        return servo


@pytest.mark.parametrize("held, table, sense, wild", [(30.0, 5.0, 1.0, 10.0), (30.0, 5.0, -1.0, -10.0),
                                                      (-28.0, 8.0, 1.0, 9.0), (35.0, -3.0, -1.0, 12.0)])
def test_one_edge_looks_misread_alike_are_checked_and_outvoted_by_well_posed_ones(held, table, sense, wild):
    world = SquareMisreadingCube(held, table, sense, 0.6, wild, 20.0)
    hand_with_block_rotate_to_parallel(world, BlockServo({}, {}))
    assert abs(_wrap90(world.held - world.table)) < 2.0 * PARALLEL_TOL


def test_on_the_cell_a_block_whose_pair_has_a_steep_edge_is_read_by_its_level_edge(monkeypatch):
    """Diagnosis seed 300 (at 21c589d: placed 11.6° off, not verified): the table block's 'pair' in the camera
    chosen includes a vertical edge (74° from x); read by its level edge and the k the other camera sees it
    with, the stack's yaw ends within the scoring's tolerance."""
    t, ctx = above_the_blocks(300)
    w = t.cell.world
    steep_pairs: list[bool] = []
    loop = rb.loop_yaws

    def recording(held, table, *args):
        pair = True
        try:
            rb.rectified_yaw(table)
        except ValueError:
            pair = False
        steep_pairs.append(pair and rb._trusted(table) is None)
        return loop(held, table, *args)
    monkeypatch.setattr(rb, "loop_yaws", recording)
    ctx.call("align-blocks")
    assert any(steep_pairs)                                  # the condition: a pair with a steep edge was seen
    assert yaw_between(w) < 10.0                              # sim.score.STACK_YAW_TOL


def face_on_with_a_leaning_vertical(level=(60.0, -3.0), vertical=(22.0, -62.0), low=(200.0, 150.0)) -> Shape:
    """A held block seen nearly face on: from its lowest corner its level bottom edge and, where a second bottom
    edge would be, its vertical edge leaning 20° in perspective (diagnosis seeds 203, 240)."""
    a = np.array(low)
    p1, pv = a + np.array(level), a + np.array(vertical)
    poly = np.array([a, p1, p1 + np.array(vertical), pv])
    cx, cy = poly.mean(axis=0)
    return Shape((float(cx), float(cy)), 1000.0, (0, 0, 1, 1), poly, (1.0, 1.0, 0.0))


@pytest.mark.parametrize("table_yaw", [25.0, 40.0])
def test_a_steep_edge_at_the_held_blocks_corner_is_not_taken_for_a_bottom_edge(table_yaw):
    """With the k the held block showed before (0.6), its level edge alone reads it; taking the leaning vertical
    for a bottom edge (chapter 6's first reading, _yaws) reads it several degrees off (the condition)."""
    held, table = face_on_with_a_leaning_vertical(), cube_bottom(table_yaw, 0.8, at=(200.0, 350.0))
    yt, _ = rb.rectified_yaw(table)
    want = yt - math.degrees(math.atan2(3.0 / 0.6, 60.0))
    assert abs(_wrap90(rb._yaws(held, table)[0] - want)) > 3.0              # the condition
    d, _ = rb.loop_yaws(held, table, None, [0.6])
    assert _wrap90(d - want) == pytest.approx(0.0, abs=0.2)


def test_with_no_k_from_anywhere_the_steep_edge_is_read_after_all():
    held, table = face_on_with_a_leaning_vertical(), cube_bottom(2.0, 0.8, at=(200.0, 350.0))   # table: one edge
    with pytest.raises(ValueError):
        rb.rectified_yaw(table)
    ks: list[float] = []
    d, _ = rb.loop_yaws(held, table, None, ks)
    assert len(ks) == 1 and d == pytest.approx(rb._yaws(held, table)[0])


def test_a_table_block_showing_one_edge_is_rectified_by_its_own_k():
    """Diagnosis seed 305: the table block (k 0.75, seen from higher) showed one edge in some looks; rectified
    by the held block's k (0.40) they read 16° off.  With the k it showed in earlier looks they agree."""
    held, table = cube_bottom(30.0, 0.4, at=(200.0, 150.0)), cube_bottom(8.0, 0.75, at=(200.0, 350.0))
    with pytest.raises(ValueError, match="one bottom edge"):
        rb.rectified_yaw(table)
    yh, kh = rb.rectified_yaw(held)
    want = rb.rectified_yaw(table, 0.75)[0] - yh
    d_own, _ = rb.loop_yaws(held, table, None, [], [0.75])
    d_other, _ = rb.loop_yaws(held, table, None, [], [])
    assert abs(_wrap90(d_other - want)) > 3.0                     # the condition: the held block's k is wrong here
    assert _wrap90(d_own - want) == pytest.approx(0.0, abs=1e-6)


def test_a_held_block_showing_one_edge_borrows_the_k_of_a_table_pair_with_a_steep_edge():
    """Diagnosis seeds 311, 320: the held block shows one edge, the table block two of which one is steep, no
    earlier look: the table's two edges give the k (as chapter 6's first reading did), no 'one bottom edge'."""
    held = cube_bottom(3.0, 0.75, at=(200.0, 150.0))
    table = face_on_with_a_leaning_vertical(low=(200.0, 350.0))
    with pytest.raises(ValueError, match="one bottom edge"):
        rb.rectified_yaw(held)
    ks: list[float] = []
    d, _ = rb.loop_yaws(held, table, None, [], ks)
    k = rb.rectified_yaw(table)[1]
    assert ks == [pytest.approx(k)]
    want = rb.rectified_yaw(table, k, rb.STEEP_DEG)[0] - rb.rectified_yaw(held, k)[0]    # the table by its level edge
    assert d == pytest.approx(want)
