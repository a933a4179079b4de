"""The ground visual routines are registered with their specifications and do their job (§7.7, figure 7-4)."""
import numpy as np
import pytest

from somass.context import Context
from somass.devices import Cell
from somass.registry import Kind, ModuleFailure, default_registry
from somass.modules import visual_routines as ground
from somass.vision import synth

NAMES = ["take-picture", "subtract-pictures", "find-moving", "get-blocks", "get-two-blocks",
         "get-three-blocks", "get-vertical-edges"]


@pytest.mark.parametrize("name", NAMES)
def test_registered_as_ground_vision_modules(name):
    spec = default_registry().spec(name)
    assert spec.level == "ground" and spec.family == "vision"
    assert spec.section and spec.returns and spec.objective
    assert all(p.kind is Kind.VALUE for p in spec.params)
    assert not spec.plan_callable


class FakeCamera:
    size = (64, 48)
    period = 0.04

    def __init__(self):
        self.calls = []

    def grab(self, window=None, colour=False):
        self.calls.append((window, colour))
        return np.zeros((48, 64, 3) if colour else (48, 64), np.uint8)


def ctx(camera=None):
    return Context(Cell(clock=None, hand=None, gripper=None, cameras={"eye": camera} if camera is not None else {},
                        primary="eye" if camera is not None else None))


def test_take_picture_uses_the_camera():
    cam = FakeCamera()
    img = default_registry().impl("take-picture")(ctx(cam), (0, 0, 10, 10), True)
    assert img.shape == (48, 64, 3) and cam.calls == [((0, 0, 10, 10), True)]
    with pytest.raises(ModuleFailure, match="take-picture: the cell has no camera"):
        ground.take_picture(ctx(None))


def test_get_blocks_and_the_counting_modules():
    rng = np.random.default_rng(0)
    img = synth.draw(rng, [synth.square(70, 70, 50, 10), synth.rectangle(180, 160, 60, 40, -20)])
    scene = ground.get_blocks(ctx(), img)
    assert len(scene.objects) == 2
    two = ground.get_two_blocks(ctx(), img)
    assert [o.area for o in two] == [o.area for o in scene.objects]
    with pytest.raises(ModuleFailure, match="get-three-blocks: saw 2 object"):
        ground.get_three_blocks(ctx(), img)


def test_get_vertical_edges():
    rng = np.random.default_rng(1)
    img = synth.draw(rng, [synth.rectangle(128, 128, 40, 100, 5)])
    edges = ground.get_vertical_edges(ctx(), img)
    assert len(edges) == 2
    assert all(abs(abs(e.angle_deg) - 90) <= 20 for e in edges)
    assert edges[0].length == pytest.approx(100, abs=4)
    flat = synth.draw(rng, [synth.rectangle(128, 128, 100, 40, 45)])
    with pytest.raises(ModuleFailure, match="get-vertical-edges: no vertical edge"):
        ground.get_vertical_edges(ctx(), flat, 10)


def test_subtract_and_find_moving_fail_by_name():
    a, b = np.zeros((4, 4), np.uint8), np.zeros((5, 5), np.uint8)
    with pytest.raises(ModuleFailure, match="subtract-pictures: the pictures differ in size"):
        ground.subtract_pictures(ctx(), a, b)
    with pytest.raises(ModuleFailure, match="find-moving:"):
        ground.find_moving(ctx(), a, b)
    assert ground.find_moving(ctx(), a, a) is None
