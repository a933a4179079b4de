"""The devices the single-camera modules use, and the frames they grab (thesis §4.5, §8.7).

A single-camera module of chapter 4 needs the manipulator, its gripper and a
camera carried by a head it can turn; the context's accessors fail by name on
a cell that lacks one (``MissingDevice``).  Grabbing a frame advances the
cell's clock by the camera's period (docs/architecture.md §5).
"""
from __future__ import annotations

import numpy as np

from somass.modules.single.views import white
from somass.vision.pipeline import grey


def rig(ctx):
    """``(hand, gripper, head, camera)``: the arm, its gripper, and the carried camera with its head."""
    head, camera = ctx.carried_camera()
    return ctx.hand(), ctx.gripper(), head, camera


def grey_frame(camera, window=None) -> np.ndarray:
    return grey(camera.grab(window))


def white_frame(camera, window=None) -> np.ndarray:
    return white(camera.grab(window, colour=True))


def size(camera) -> tuple[int, int]:
    """The camera's frame size (width, height) in pixels."""
    w, h = camera.size
    return int(w), int(h)


def embed(camera, win, patch) -> np.ndarray:
    """A full-size black frame with *patch* (grabbed through window *win*) in its place."""
    frame = size(camera)
    full = np.zeros((frame[1], frame[0]), np.uint8)
    x, y = win[0], win[1]
    full[y:y + patch.shape[0], x:x + patch.shape[1]] = patch
    return full
