"""``somass run`` on chapter 6's cell (issue 14, thesis §6.9): the gaps before release from the truth, the head's
views in the video, and neither changing the run.

The run is "scored from the truth: the top block's offset and yaw over the bottom one, and the gap just
before release"; ``--video`` shows the head's two views beside the overview as the head moves.  Both are read
by observers (``sim/active_score.py``'s recorders, ``sim/active_video.py``'s grabbers that never advance the
clock and draw their own noise), so the run's numbers are those of a run without them.
"""
from __future__ import annotations

import numpy as np

from sim.active_score import run_measures
from sim.active_video import head_views
from sim.cell import build
from sim.session import Recorder
from somass.context import Context
from somass.trials.run_report import render

CELL = "plans/cells/active.toml"


def first_views(video: bool):
    """view-separate and view-facing on seed 4 (both cameras start merged), with or without the video's views."""
    c = build(CELL, 4)
    frames = []
    if video:
        compose = head_views(c)
        assert compose is not None

        class Keep(Recorder):
            def shoot(self):
                frames.append(self.compose(self.camera.grab(colour=True)))
        c.world.add_actor(Keep(c.overview, 1.0, compose=compose))
    ctx = Context(c.devices)
    moves = (ctx.call("view-separate"), ctx.call("view-facing"))
    head = c.devices.heads["adept"]
    return (moves, c.world.now, tuple(np.round(head.truth.position, 9)), head.pan, head.tilt,
            tuple(g.grabs for g in c.devices.cameras.values())), frames


def test_the_video_shows_both_head_views_and_does_not_change_the_run():
    plain, none = first_views(False)
    watched, frames = first_views(True)
    assert watched == plain and not none
    assert len(frames) >= 3
    h, w = frames[0].shape[:2]
    assert (h, w) == (600, 800 + 300)                       # the overview, the two views stacked beside it
    views = [f[:, 800:] for f in frames]
    # the head moves: its views change from frame to frame, and they show the wooden blocks (red over blue)
    assert any(np.abs(a.astype(int) - b.astype(int)).mean() > 1.0 for a, b in zip(views, views[1:]))
    for half in (views[-1][:300], views[-1][300:]):
        wood = (half[..., 2].astype(int) - half[..., 0].astype(int)) > 40
        assert wood.sum() > 50


def test_only_the_active_cell_gets_head_views_and_gap_measures():
    active = build(CELL, 3)
    assert head_views(active) is not None
    gaps = run_measures(active)
    assert gaps is not None and gaps() == {"gap_before_release_mm": None, "gap_at_visual_stop_mm": None,
                                           "stack_offset_mm": None, "stack_yaw_deg": None}
    other = build("plans/cells/stereo.toml", 3)
    assert head_views(other) is None and run_measures(other) is None


def test_the_html_report_shows_the_gaps():
    rep = {"plan": "stack-two-blocks.txt", "seed": 3, "sim_time_s": 1.0, "wall_time_s": 1.0, "lines_executed": 9,
           "error": None, "events": [], "verified": True, "reasons": [],
           "parts": {"b1": {"cells": [[0, 0, 1]], "in_place": True, "position_error_mm": 1.1, "yaw_error_deg": 0.5}},
           "measures": {"gap_before_release_mm": 0.0, "gap_at_visual_stop_mm": 1.234, "stack_yaw_deg": 0.5}}
    html = render(rep, [], [], "somass run stack-two-blocks --seed 3 --report r.html")
    assert "Measured from the truth" in html and "gap before release" in html
    assert "gap at the visual stop" in html and "1.23 mm" in html and "0.50°" in html
    del rep["measures"]
    assert "Measured from the truth" not in render(rep, [], [], "somass run")
