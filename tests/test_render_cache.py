"""A window is the full frame cropped, to the bit (sim/render.py ``Renderer._window_frame``; thesis §8.7).

The routines grab small windows in their tight loops (§8.7), and the
renderer draws a window on a full-frame canvas it keeps from frame to frame
(put back to the cloth only where the last window drew).  That is an
optimisation, so it must not change a pixel: every case below draws a
sequence of frames through one renderer's windows and compares each with a
fresh renderer's full frame, cropped — a moving hand over static parts, a
camera that moves, windows at the edges and corners and partly outside,
colour and grey interleaved, at several gain steps.
"""
from __future__ import annotations

import numpy as np
import pytest

from camera_fake import hand_solids
from sim.camera import PinholeCamera, aimed
from sim.render import Lamp, Renderer, Sensor
from sim.solid import Solid
from somass.geometry import Transform

SIZE = (512, 512)
VIEW = PinholeCamera(aimed((0.0, 0.0, 0.0), 700.0, 90.0, 45.0), 900.0, SIZE)
LAMP = Lamp(position=(-600.0, 150.0, 1200.0))     # long shadows, so a shadow crosses windows
STEP = 64                                          # gain 1.0


def parts() -> list[Solid]:
    """Static wood: an L of three cubes, a lying bar and a single cube standing on the bar."""
    out = [Solid(Transform.xyz_rz(-60.0 + 30.0 * i, 10.0, 15.0, 10.0), (30.0, 30.0, 30.0), "wood", "L") for i in range(2)]
    out.append(Solid(Transform.xyz_rz(-30.0, 40.0, 15.0, 10.0), (30.0, 30.0, 30.0), "wood", "L"))
    out.append(Solid(Transform.xyz_rz(50.0, -40.0, 15.0, -25.0), (90.0, 30.0, 30.0), "wood", "bar"))
    out.append(Solid(Transform.xyz_rz(50.0, -40.0, 45.0, -25.0), (30.0, 30.0, 30.0), "wood", "top"))
    return out


def scene(k: int) -> list[Solid]:
    """Frame *k*: the parts, and the hand coming down and across over them."""
    return parts() + hand_solids(-80.0 + 9.0 * k, -20.0 + 4.0 * k, 120.0 - 8.0 * k, yaw=3.0 * k)


def camera(k: int, moving: bool) -> PinholeCamera:
    if not moving:
        return VIEW
    return PinholeCamera(aimed((0.0, 0.0, 0.0), 700.0 - 5.0 * k, 90.0 + 0.7 * k, 45.0 - 0.3 * k), 900.0, SIZE)


def fresh(exact: bool = False) -> Renderer:
    return Renderer(SIZE, LAMP, Sensor(exact=exact), np.random.default_rng(3), 3)


def full_cropped(cam, solids, window, colour, step, exact: bool = False) -> np.ndarray:
    """The reference: a fresh renderer's full frame, cropped."""
    r = fresh(exact)
    ch = 3 if colour else 1
    r._plates = []
    img = r._frame(cam, cam, solids, 0, 0, SIZE[0], SIZE[1], ch, step)
    x, y, w, h = r._clip(window)
    return img[y:y + h, x:x + w]


def windowed(r: Renderer, cam, solids, window, colour, step) -> np.ndarray:
    ch = 3 if colour else 1
    x, y, w, h = r._clip(window)
    r._plates = []
    return r._frame(cam, cam.window(x, y, w, h), solids, x, y, w, h, ch, step)


# (name, windows frame by frame, colour frame by frame, camera moves, gain steps[, exact sensor])
TRACK = [(150 + 9 * k, 200 + 4 * k, 40, 40) for k in range(8)]
CASES = [
    ("tracking windows follow the hand, colour", TRACK, [True] * 8, False, [STEP]),
    ("tracking windows, grey", TRACK, [False] * 8, False, [STEP]),
    ("one fixed window, the hand passes through it", [(170, 190, 90, 70)] * 8, [True] * 8, False, [STEP]),
    ("windows at the four corners and edges", [(0, 0, 64, 48), (448, 0, 64, 64), (0, 464, 80, 48),
                                              (430, 440, 82, 72), (0, 200, 30, 100), (500, 100, 12, 300),
                                              (200, 0, 100, 8), (150, 505, 200, 7)],
     [True, False] * 4, False, [STEP]),
    ("windows partly outside the image", [(-20, -10, 60, 50), (480, 490, 64, 64), (-5, 300, 40, 40),
                                          (300, -30, 50, 60)] * 2, [True, False] * 4, False, [STEP]),
    ("colour and grey interleaved, the window jumping about", [TRACK[k] if k % 2 else (300, 330, 120, 100)
                                                              for k in range(8)],
     [k % 3 == 0 for k in range(8)], False, [STEP]),
    ("the camera moves every frame", TRACK, [True, True, False, True, False, True, True, False], True, [STEP]),
    ("the gain step changes", TRACK, [True] * 8, False, [60, 60, 61, 70, 70, 55, 64, 64]),
    ("a window the size of the frame", [(0, 0, 512, 512), (100, 100, 50, 50)] * 4, [True, False] * 4, False, [STEP]),
    # the exact sensor (sim.depth_order, sim.outline): the order is settled on the whole frame, then windowed
    ("exact sensor: tracking windows", TRACK, [True, False] * 4, False, [STEP], True),
    ("exact sensor: edges, the camera moving", [(0, 0, 64, 48), (448, 0, 64, 64), (430, 440, 82, 72),
                                               (-5, 300, 40, 40)] * 2, [True, False] * 4, True, [STEP], True),
]


@pytest.mark.parametrize("name, windows, colours, moving, steps, exact", [c if len(c) == 6 else (*c, False) for c in CASES],
                         ids=[c[0] for c in CASES])
def test_a_window_is_the_full_frame_cropped_to_the_bit(name, windows, colours, moving, steps, exact):
    r = fresh(exact)
    for k, (window, colour) in enumerate(zip(windows, colours)):
        step = steps[k % len(steps)]
        cam, solids = camera(k, moving), scene(k)
        got = windowed(r, cam, solids, window, colour, step)
        want = full_cropped(cam, solids, window, colour, step, exact)
        assert got.shape == want.shape
        diff = np.count_nonzero(got != want)
        assert diff == 0, f"frame {k}, window {window}: {diff} values differ"


def test_the_window_has_something_in_it():
    """The cases are not vacuous: the tracking windows see the fingertips, the parts and a shadow."""
    r = fresh()
    img = windowed(r, VIEW, scene(2), (150, 200, 120, 90), False, STEP)
    assert img.max() > 150 and img.min() < 20 and img.std() > 20


@pytest.mark.parametrize("colour", [False, True])
def test_a_grabbed_window_is_the_grabbed_full_frame_cropped_noise_and_all(colour):
    """Through ``render``: the same seeded noise at the same offsets, the same gain, the same bytes."""
    window = (140, 190, 64, 48)
    full, win = fresh(), fresh()
    full.gain = win.gain = 1.0
    for k in range(3):
        a = full.render(VIEW, scene(k), colour=colour, dt=0.04)
        b = win.render(VIEW, scene(k), colour=colour, window=window, dt=0.04)
        x, y, w, h = window
        assert np.array_equal(b, a[y:y + h, x:x + w]), k
        full.gain = win.gain = 1.0             # the full frame's gain loop would move on; keep both at one step


def test_the_canvas_is_put_back_where_a_window_drew():
    """After a window, a window elsewhere sees nothing of what the first one drew (the hand has gone)."""
    r = fresh()
    windowed(r, VIEW, scene(3), (150, 200, 120, 90), True, STEP)
    alone = windowed(r, VIEW, parts(), (150, 200, 120, 90), True, STEP)
    assert np.array_equal(alone, full_cropped(VIEW, parts(), (150, 200, 120, 90), True, STEP))
