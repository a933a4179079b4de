"""Chapter 5's ``calibrate`` from a view the head chose, where two of its three moves look alike (thesis §5.2).

Diagnosis seed 100: view-facing leaves the head where the RTX's shoulder and elbow moves both shift the hand
along the images' x (condition 48 > 25), and ``pick`` failed 'J is ill-conditioned'.  ``calibrate`` now moves
once more along the image direction the three moves saw worst and solves J from the four by least squares.
The condition (the three moves' condition over the bound) is checked on the cell before the outcome.
"""
from __future__ import annotations

import numpy as np

import somass.modules.stereo.calibrate as cal_mod
from sim.active_score import trial
from somass.context import Context
from somass.registry import Ref

CELL = "plans/cells/active.toml"


def test_an_ill_conditioned_calibration_moves_a_fourth_time_and_is_well_conditioned(monkeypatch):
    t = trial(CELL, 100)
    ctx = Context(t.devices)
    ctx.call("view-separate")
    ctx.call("view-facing")
    box: dict = {}
    ctx.call("choose-block", Ref("b", lambda: box["b"], lambda v: box.__setitem__("b", v)))
    seen: list[float] = []
    condition = cal_mod.condition

    def recording(vectors):
        c = condition(vectors)
        seen.append(c)
        return c
    monkeypatch.setattr(cal_mod, "condition", recording)
    hand = ctx.call("find-hand-stereo")
    cal, _ = ctx.call("calibrate", hand)
    assert seen[0] > cal_mod.MAX_CONDITION                      # the condition: the three moves look alike
    assert cal.moves.shape == (4, 3) and cal.condition <= cal_mod.MAX_CONDITION
    assert cal_mod.calibration_moves(cal) == 5                   # m2 doubled once, and the fourth
    # the four moves agree with the J they give (least squares, not three exact and one ignored)
    resid = cal.vectors[:, :3] - cal.moves @ cal.J.T
    assert float(np.abs(resid).max()) < 2.0


def test_three_moves_still_give_the_exact_solution():
    moves = np.diag([2.0, 2.0, 12.0])
    J = np.array([[5.0, 1.0, 0.2], [4.0, -1.0, 0.1], [0.5, 2.0, -1.0], [0.4, 2.1, -0.9]])
    vectors = moves @ J.T
    assert np.allclose(cal_mod.jacobian(moves, vectors), J)
    four = np.vstack([moves, [[-2.0, 4.0, 0.0]]])
    assert np.allclose(cal_mod.jacobian(four, four @ J.T), J)
