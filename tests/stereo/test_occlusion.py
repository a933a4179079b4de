"""Occlusion where the hand, a held block and the blocks on the table overlap in depth (sim/render.py).

The renderer paints faces far to near.  Here it is checked against a
reference that knows nothing of its ordering: a ray through each pixel,
intersected with every solid (an oriented box, by slabs), the nearest hit's
material.  On the stereo cell, configurations where the fingers, a held block
and a table block overlap in a camera's view; away from the outlines (a pixel
either side), the wood and the white paint must be where the reference says.
"""
from __future__ import annotations

import numpy as np
import pytest

from sim.cell import build
from somass.geometry import Transform
from somass.modules.single.views import white
from somass.modules.stereo.design import WHITE_LEVEL, WOOD_REDNESS

STRIDE = 3          #: pixels between the reference's rays (a sample of the frame)
HAND = ("hand", "finger", "fingertip", "marker")


def reference(cam, solids) -> np.ndarray:
    """The material of the nearest solid along each sampled pixel's ray ('' where none: the cloth)."""
    w, h = cam.size
    us, vs = np.meshgrid(np.arange(0, w, STRIDE) + 0.5, np.arange(0, h, STRIDE) + 0.5)
    cx, cy = cam.centre
    d_cam = np.stack([(us - cx) / cam.focal, (vs - cy) / cam.focal, np.ones_like(us)], -1).reshape(-1, 3)
    R = cam.pose.matrix[:3, :3]
    d = d_cam @ R.T
    o = np.asarray(cam.pose.matrix[:3, 3])
    best = np.full(len(d), np.inf)
    mat = np.full(len(d), "", dtype=object)
    for s in solids:
        m = s.pose.matrix
        Rs, c = m[:3, :3], m[:3, 3]
        ol = (o - c) @ Rs          # the ray in the box's frame
        dl = d @ Rs
        half = np.asarray(s.size) / 2.0
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (-half - ol) / dl
            t2 = (half - ol) / dl
        tn = np.nanmax(np.minimum(t1, t2), axis=1)
        tf = np.nanmin(np.maximum(t1, t2), axis=1)
        hit = (tn <= tf) & (tf > 0) & (tn < best)
        best[hit] = tn[hit]
        mat[hit] = s.material
    return mat.reshape(us.shape)


def scene(seed: int, where: str):
    """The stereo cell with b2 held in front of b1 (as the cameras see it), or the open hand in front of b3."""
    c = build("plans/cells/stereo.toml", seed)
    arm, g, w = c.devices.hand, c.devices.gripper, c.world
    if where == "open":
        b = w.parts["b3"]
        arm.move_to(Transform.xyz_rz(b.x, b.y + 40.0, 40.0, 90.0))
        arm.wait()
        return c
    p = w.parts["b2"]
    arm.move_to(Transform.xyz_rz(p.x, p.y, 60.0, p.yaw + 90.0))
    arm.wait()
    arm.move(0.0, 0.0, p.z - arm.here().position[2])
    arm.wait()
    g.close()
    g.wait()
    assert w.held == "b2"
    b = w.parts["b1"]
    # between the block and the cameras (they look from +y), low enough to overlap it in the images
    arm.move_to(Transform.xyz_rz(b.x, b.y + 70.0, 70.0, 90.0))
    arm.wait()
    return c


@pytest.mark.parametrize("where", ["held", "open"])
@pytest.mark.parametrize("camera", ["left", "right"])
def test_what_is_in_front_hides_what_is_behind(where, camera):
    c = scene(5, where)
    grabber = c.devices.cameras[camera]
    img = grabber.grab(colour=True)
    ref = reference(grabber._optics(), c.world.solids())
    sample = img[STRIDE // 2::STRIDE, STRIDE // 2::STRIDE][: ref.shape[0], : ref.shape[1]]
    wood = (sample[..., 2].astype(int) - sample[..., 0].astype(int)) > WOOD_REDNESS
    paint = white(sample) > WHITE_LEVEL
    # away from the outlines: the four neighbours in the sample agree with the pixel
    same = np.ones(ref.shape, bool)
    for axis in (0, 1):
        for shift in (1, -1):
            same &= np.roll(ref, shift, axis=axis) == ref
    inner = same.copy()
    inner[[0, -1], :] = inner[:, [0, -1]] = False
    want_wood = (ref == "wood") & inner
    want_paint = (ref == "fingertip") & inner
    not_wood = np.isin(ref, ["hand", "finger", "marker"]) & inner
    behind = reference(grabber._optics(), [x for x in c.world.solids() if x.material not in HAND])
    hidden = not_wood & (behind == "wood")
    assert want_wood.sum() > 200 and hidden.sum() > 20                   # the hand does hide some wood here
    assert (wood[want_wood]).mean() > 0.98
    assert (~wood[not_wood]).mean() > 0.98
    assert (~wood[hidden]).mean() > 0.98                                 # the black hand hides the wood behind it
    if want_paint.sum() > 10:
        assert (paint[want_paint]).mean() > 0.9
