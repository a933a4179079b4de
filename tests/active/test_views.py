"""The view modules on chapter 6's cell (thesis §6.3, §6.5, appendix A), checked against the truth.

``view-separate`` from starts where one or both cameras see the blocks merged (figure 6-4) ends with
neither seeing them merged; ``view-facing`` ends with the pair square to the head; a view module whose
assumption is broken fails by its own name.  The truth (the blocks' places, the true lenses) is read here
only; the modules get devices that offer nothing but their protocols.  ``view-closeup`` and ``view-gap``
need a block in the hand: ``test_stack_two_blocks`` checks them on the way to a stack.
"""
from __future__ import annotations

import numpy as np
import pytest

from sim.active_truth import occluded_cameras
from sim.cell import build
from somass.registry import ModuleFailure

CELL = "plans/cells/active.toml"


@pytest.mark.parametrize("seed, merged", [(4, ("left", "right")), (11, ("left",)), (21, ("right",))])
def test_view_separate_resolves_an_occluded_start(seed, merged, strict):
    c = build(CELL, seed)
    assert occluded_cameras(c) == merged                 # the start is as the table says
    moves = strict(c).call("view-separate")
    assert moves >= 1 and occluded_cameras(c) == ()


def test_view_separate_does_nothing_when_nothing_is_merged(strict):
    c = build(CELL, 3)
    assert occluded_cameras(c) == ()
    assert strict(c).call("view-separate") == 0


def test_view_facing_squares_the_head_to_the_pair(strict):
    """Facing: both blocks the same distance from the head, to within a few mm (they are 10 cm apart).  Each
    camera is toed in by 13° (verged 38 cm ahead), so the mean of the two cameras' depths is the head's."""
    c = build(CELL, 3)
    ctx = strict(c)
    ctx.call("view-separate")
    before = depths(c)
    assert ctx.call("view-facing") >= 1
    after = depths(c)
    assert abs(np.mean(after)) < 8.0 < abs(np.mean(before))


def depths(c) -> list[float]:
    """Per camera, b1's depth minus b2's along the true line of sight (mm)."""
    out = []
    for cam in ("left", "right"):
        lens = c.devices.cameras[cam].lens
        pts = np.array([c.world.part_pose(n).position for n in ("b1", "b2")])
        d = lens.depth(pts)
        out.append(float(d[0] - d[1]))
    return out


@pytest.mark.parametrize("module", ["view-facing", "view-closeup", "choose-block"])
def test_a_view_that_needs_the_blocks_apart_fails_by_name_on_a_merged_start(module, strict):
    c = build(CELL, 4)
    with pytest.raises(ModuleFailure, match=f"^{module}: .*(not two apart|not see the two blocks apart)"):
        strict(c).call(module, *(() if module != "choose-block" else (Box(),)))


class Box:
    """An out parameter."""

    def set(self, v):
        self.value = v
