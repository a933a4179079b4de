"""Close views on the active cell: occlusion, the gap between two blocks, sharp edges (thesis §6.6, §6.7, figure 6-7).

Mating needs "a side view that can see the edge view of the mating surfaces"
(§6.3), close enough that a gap under 5 pixels is under a millimetre (§6.7).
Here the RTX holds b2 over b1 with a known gap (set from the truth), one of
the head's cameras looks at the gap from the side, horizontally, from 15 or
25 cm, and the frame is checked against a ray cast through every sampled
pixel that knows nothing of the renderer's painter's order: the hand,
fingers and held block hide what is behind them, the gap shows as dark rows
as many as it spans, and the edges go from wood to gap within two pixels.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from sim.cell import build
from sim.cellfile import load
from sim.head import Aim
from somass.geometry import Transform
from somass.modules.single.views import white
from somass.modules.stereo.design import WOOD_REDNESS

CELL = "plans/cells/active.toml"
HAND = ("hand", "finger", "fingertip", "marker")
#: Grey levels: a fingertip's face, even the one turned from the lamp, is brighter than the black hand and cloth.
PAINT = 50


def cast(cam, solids, us, vs) -> tuple[np.ndarray, np.ndarray]:
    """The nearest solid's material along the ray through each pixel (us, vs) ('' for none), and the world z
    of the normal of the face it enters by (0 for none): a face turned down (z < 0) has the lamp's ambient
    light only, and shows dark."""
    cx, cy = cam.centre
    d = np.stack([(us - cx) / cam.focal, (vs - cy) / cam.focal, np.ones_like(us)], -1).reshape(-1, 3)
    d = d @ cam.pose.matrix[:3, :3].T
    o = np.asarray(cam.pose.matrix[:3, 3])
    best = np.full(len(d), np.inf)
    mat = np.full(len(d), "", dtype=object)
    up = np.zeros(len(d))
    for s in solids:
        m = s.pose.matrix
        R, c = m[:3, :3], m[:3, 3]
        ol, dl = (o - c) @ R, d @ R
        half = np.asarray(s.size) / 2.0
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (-half - ol) / dl, (half - ol) / dl
        near = np.minimum(t1, t2)
        tn = np.nanmax(near, axis=1)
        tf = np.nanmin(np.maximum(t1, t2), axis=1)
        hit = (tn <= tf) & (tf > 0) & (tn < best)
        best[hit], mat[hit] = tn[hit], s.material
        axis = np.nanargmax(np.where(np.isnan(near), -np.inf, near), axis=1)
        entry = -np.sign(dl[np.arange(len(d)), axis])              # the entry face's outward normal, in-box
        up[hit] = (R[2, axis] * entry)[hit]
    return mat.reshape(np.shape(us)), up.reshape(np.shape(us))


def held_over(seed: int, gap: float, shift: float = 0.0, physics: dict | None = None):
    """The cell with b2 in the hand, parallel to b1 and about *gap* mm above it (set from the truth), and the true gap.

    *shift* puts b2 that many mm off b1's centre along b1's own x axis; *physics* replaces the cell's
    ``[physics]`` table.
    """
    spec = load(CELL)
    c = build(spec if physics is None else spec.with_tables(physics=physics), seed)
    arm, g, w = c.devices.hand, c.devices.gripper, c.world
    p, b = w.parts["b2"], w.parts["b1"]
    arm.move_to(Transform.xyz_rz(p.x, p.y, 80.0, p.yaw + 90.0))
    arm.wait()
    arm.move(0.0, 0.0, p.z - arm.here().position[2])
    arm.wait()
    g.close()
    g.wait()
    assert w.held == "b2"
    arm.move(0.0, 0.0, 60.0)
    arm.wait()
    for _ in range(5):      # the RTX is not precise: correct from the truth until the held block is placed
        hp = w.part_pose("b2")
        turn = (b.yaw - hp.yaw + 45.0) % 90.0 - 45.0
        x, y, z = hp.position
        ux, uy = math.cos(math.radians(b.yaw)), math.sin(math.radians(b.yaw))
        arm.move(b.x + shift * ux - x, b.y + shift * uy - y, (b.z + b.cube / 2 + gap + w.parts["b2"].cube / 2) - z)
        arm.wait()
        if abs(turn) > 0.05:
            arm.rotate(turn)
            arm.wait()
    hp = w.part_pose("b2")
    assert abs((hp.yaw - b.yaw + 45.0) % 90.0 - 45.0) < 1.0
    true_gap = hp.position[2] - w.parts["b2"].cube / 2 - (b.z + b.cube / 2)
    assert abs(true_gap - gap) < 0.6                         # the RTX's repeatability
    return c, true_gap


def look_from_side(c, side: str, distance: float, angle: float = 0.0, above: float = 0.0):
    """Aim the head so camera *side* looks horizontally at b1's top edge, *above* mm over it, from *distance*.

    *angle* (degrees) is the direction of view from the hand's x axis: 0 looks across the jaw (the
    fingers at the blocks' sides, the mating view), 60 has the near finger in front of the held block.
    """
    w, head = c.world, c.devices.heads["adept"]
    b = w.parts["b1"]
    target = np.array([b.x, b.y, b.z + b.cube / 2 + above])
    psi = math.radians(w.hand_pose.yaw + angle)             # the hand's x axis is across the jaw
    away = np.array([math.cos(psi), math.sin(psi), 0.0])
    eye = target + distance * away
    g = head.geometry
    toe = math.degrees(math.atan2(g.baseline / 2.0, g.verge))
    heading = math.degrees(math.atan2(-away[1], -away[0])) + (toe if side == "left" else -toe)
    h = math.radians(heading)
    right = np.array([math.sin(h), -math.cos(h), 0.0])
    centre = eye + (g.baseline / 2.0) * right * (1.0 if side == "left" else -1.0)
    head._command(Aim(tuple(centre), heading, 0.0))
    head.wait()
    cam = c.devices.cameras[side]
    uv = cam.lens.project([target])[0]
    assert np.hypot(*(uv - np.array([255.5, 255.5]))) < 3.0   # the gap is in the middle of that camera's view
    return cam, target


SCENES = [(3, 3.0, "left", 150.0), (3, 1.0, "right", 150.0), (8, 3.0, "right", 250.0), (17, 1.5, "left", 200.0)]


@pytest.mark.parametrize("seed,gap,side,distance", SCENES)
def test_close_up_occlusion_matches_a_ray_cast(seed, gap, side, distance):
    c, true_gap = held_over(seed, gap)
    cam, _ = look_from_side(c, side, distance, 60.0)
    img = cam.grab(colour=True)
    lens, solids = cam.lens, c.world.solids()
    step = 3
    us, vs = np.meshgrid(np.arange(0, 512, step) + 0.5, np.arange(0, 512, step) + 0.5)
    ref, _ = cast(lens, solids, us, vs)
    sample = img[step // 2::step, step // 2::step][: ref.shape[0], : ref.shape[1]]
    wood = (sample[..., 2].astype(int) - sample[..., 0].astype(int)) > WOOD_REDNESS
    paint = white(sample) > PAINT
    inner = np.ones(ref.shape, bool)
    for axis in (0, 1):
        for shift in (1, -1):
            inner &= np.roll(ref, shift, axis=axis) == ref
    inner[[0, -1], :] = inner[:, [0, -1]] = False
    want_wood = (ref == "wood") & inner
    not_wood = np.isin(ref, ["hand", "finger", "marker", ""]) & inner
    assert want_wood.sum() > 1500                       # close: the blocks fill much of the view
    assert wood[want_wood].mean() > 0.99
    assert (~wood[not_wood]).mean() > 0.99
    behind, _ = cast(lens, [s for s in solids if s.material not in HAND], us, vs)
    hidden = np.isin(ref, HAND) & inner & (behind == "wood")
    assert hidden.sum() > 10 and (~wood[hidden]).mean() > 0.98      # the fingers hide the wood behind them
    tips = (ref == "fingertip") & inner
    assert tips.sum() > 10
    assert paint[tips].mean() > 0.95 and (~wood[tips]).mean() > 0.98


@pytest.mark.parametrize("seed,gap,side,distance", SCENES)
def test_the_gap_shows_as_wide_as_it_is(seed, gap, side, distance):
    """Down a column across the faces, the dark rows between the blocks span the gap's true width in pixels.

    The true width is the ray cast's, at a tenth of a pixel; the rendered one is the sum over the rows of
    how much of each is not wood (its redness between the gap's middle and the wood's beside it), so
    anti-aliased edge rows count by their share.  A plain threshold at chapter 5's WOOD_REDNESS counts them as wood or not, a
    pixel either side at most.
    """
    c, true_gap = held_over(seed, gap)
    # just above the gap's top: the held block's underside (lit by the ambient light only) is out of sight
    cam, target = look_from_side(c, side, distance, 0.0, true_gap + 0.5)
    img = cam.grab(colour=True).astype(float)
    lens = cam.lens
    u0 = int(round(lens.project([target])[0][0]))
    fine = np.arange(0.0, 512.0, 0.1) + 0.05
    widths = []
    for u in range(u0 - 12, u0 + 13, 4):              # columns across the middle of the faces
        mat, up = cast(lens, c.world.solids(), np.full(len(fine), u + 0.5), fine)
        idx = np.nonzero((mat == "wood") & (up > -0.5))[0]           # lit wood (not a block's underside)
        jumps = np.nonzero(np.diff(idx) > 1)[0]
        assert len(jumps) == 1, "one gap between two wood runs in this column"
        top, bottom = fine[idx[jumps[0]]], fine[idx[jumps[0] + 1]]      # the gap's true edges (px)
        want = bottom - top
        red = img[:, u, 2] - img[:, u, 0]
        r0, r1 = int(top) - 4, int(bottom) + 4                          # rows of wood either side
        wood_red = 0.5 * (red[r0 - 3:r0].mean() + red[r1 + 1:r1 + 4].mean())
        mid = int(round((top + bottom) / 2))
        bg_red = float(np.median(red[mid - 1:mid + 2]))                  # what shows through the gap
        share = np.clip((red[r0:r1 + 1] - bg_red) / (wood_red - bg_red), 0.0, 1.0)
        got = float((1.0 - share).sum())
        assert abs(got - want) <= 0.75, f"column {u}: the gap is {want:.2f} px, rendered {got:.2f}"
        dark = red[r0:r1 + 1] <= WOOD_REDNESS
        assert abs(int(dark.sum()) - want) <= 2.0
        grey = img[:, u].mean(axis=1)
        assert grey[mid] < grey[r0 - 3:r0].mean() - 20.0       # the gap's middle row: darker than the wood, beyond noise
        widths.append(want)
    # 0.5 mm above the gap it is seen between the held block's near bottom edge (half a block nearer than
    # the target) and the table block's far top edge (half a block beyond it)
    near, far = distance - c.world.parts["b1"].cube / 2, distance + c.world.parts["b1"].cube / 2
    assert np.mean(widths) == pytest.approx(lens.focal * ((true_gap + 0.5) / far - 0.5 / near), abs=0.5)


@pytest.mark.parametrize("seed,gap,side,distance", SCENES[:2])
def test_edges_are_sharp_up_close(seed, gap, side, distance):
    """Across the held block's bottom edge the grey level goes from wood to gap within two pixels."""
    c, true_gap = held_over(seed, gap)
    cam, target = look_from_side(c, side, distance)
    grey = cam.grab().astype(float)
    lens = cam.lens
    u0 = int(round(lens.project([target])[0][0]))
    rows = np.arange(512) + 0.5
    for u in (u0 - 8, u0, u0 + 8):
        mat, _ = cast(lens, c.world.solids(), np.full(512, u + 0.5), rows)
        idx = np.nonzero(mat == "wood")[0]
        edge = idx[np.nonzero(np.diff(idx) > 1)[0][0]]          # the held block's last wood row
        col = grey[:, u]
        hi, lo = col[edge - 5:edge - 1].mean(), col[edge + 2:edge + 3].min()
        assert hi - lo > 20.0                                   # a step well above the noise (sd 2)
        ramp = col[edge - 2:edge + 3]
        # 10 % to 90 % of the step within two pixels
        inside = np.nonzero((ramp < lo + 0.9 * (hi - lo)) & (ramp > lo + 0.1 * (hi - lo)))[0]
        assert len(inside) <= 2


@pytest.mark.parametrize("seed,mu,rides", [(3, None, True), (8, None, True), (3, 0.0, False)])
def test_a_block_on_a_block_rides_with_it(seed, mu, rides):
    """Released onto b1, b2 rests on it; b1 pushed, b2 rides along on it (support friction, sim/support.py).

    b2 rests 8 mm off b1's centre away from the push, so the fingers pushing b1's face never touch it:
    only its friction to b1 can carry it.  The RTX's hand moves at its joints' 30°/s, some 130 mm/s
    here, so b1 starts at once and b2 slips until friction (μ 0.3) has it up to speed:
    v²/(2μg) ≈ 3 mm.  Without friction between parts (μ 0) b2 stays where it was until the fingers,
    having pushed b1 8 mm under it, meet its face too.
    """
    physics = None if mu is None else {"level": 40.0, "mu_part": mu}
    c, _ = held_over(seed, 1.0, shift=8.0, physics=physics)
    w, arm, grip = c.world, c.devices.hand, c.devices.gripper
    grip.open()
    grip.wait()
    b1, b2 = w.parts["b1"], w.parts["b2"]
    assert w.held is None and b2.bottom == pytest.approx(b1.top, abs=0.01)
    u = np.array([math.cos(math.radians(b1.yaw)), math.sin(math.radians(b1.yaw))])
    assert abs((b2.x - b1.x, b2.y - b1.y) @ u - 8.0) < 1.5
    arm.move(0.0, 0.0, 80.0)
    arm.wait()
    start1, start2 = np.array([b1.x, b1.y]), np.array([b2.x, b2.y])
    # the closed fingers come down 70 mm behind b1's -x face, at its height, and push it along its x
    behind = start1 - 70.0 * u
    arm.move_to(Transform.xyz_rz(float(behind[0]), float(behind[1]), 120.0, b1.yaw))
    arm.wait()
    grip.close()
    grip.wait()
    arm.move_to(Transform.xyz_rz(float(behind[0]), float(behind[1]), 20.0, b1.yaw))
    arm.wait()
    arm.move(*(60.0 * u), 0.0)
    arm.wait()
    pushed = (np.array([b1.x, b1.y]) - start1) @ u
    carried = (np.array([b2.x, b2.y]) - start2) @ u
    assert pushed > 10.0                                            # b1 was pushed
    assert not [e for e in w.events if e.kind == "topple"]
    if rides:
        assert b2.bottom == pytest.approx(b1.top, abs=0.01)        # b2 is still on it
        assert pushed - 4.0 < carried <= pushed + 0.1               # and rode with it, but for the start's slip
    else:                   # left behind until the fingers, having pushed b1 8 mm under it, meet it too
        assert carried < pushed - 7.0
