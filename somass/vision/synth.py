"""Synthetic scenes with known geometry, for testing and benchmarking the visual routines (§8.2.3, figures 8-2 to 8-5).

The thesis chose its threshold from pictures of typical scenes: a part on
the black cloth, wood with its wide spread of grey, shadows that make the
histogram trimodal, a small window where the part fills more of the picture
(figures 8-2 to 8-5).  This draws such scenes with exactly known polygons,
so a test can check corners, areas and centroids against the truth.  All
randomness comes from the caller's seeded ``numpy.random.Generator``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class Look:
    """Grey levels of the scene's materials (mean, sd), and its disturbances."""

    cloth: tuple[float, float] = (30.0, 4.0)     #: black cloth: dark, low variance
    wood: tuple[float, float] = (150.0, 18.0)    #: wood: mid grey, wide spread
    grain: float = 0.0                           #: amplitude of wood grain stripes (grey levels)
    shadow: float = 0.0                          #: how much darker than the cloth a shadow is (0: none)
    noise: float = 0.0                           #: sensor noise sd added everywhere


def square(cx: float, cy: float, side: float, angle_deg: float) -> np.ndarray:
    """The 4 vertices of a square centred at (cx, cy), rotated by *angle_deg* (y down)."""
    return rectangle(cx, cy, side, side, angle_deg)


def rectangle(cx: float, cy: float, w: float, h: float, angle_deg: float) -> np.ndarray:
    a = math.radians(angle_deg)
    c, s = math.cos(a), math.sin(a)
    pts = np.array([(-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2)])
    return pts @ np.array([[c, s], [-s, c]]) + (cx, cy)


def ell(cx: float, cy: float, unit: float, angle_deg: float) -> np.ndarray:
    """The 6 vertices of an L of three unit squares (a Soma ``ell`` seen from above), rotated about (cx, cy)."""
    u = unit
    pts = np.array([(0, 0), (u, 0), (u, 2 * u), (2 * u, 2 * u), (2 * u, 3 * u), (0, 3 * u)], dtype=float)
    pts -= pts.mean(axis=0)
    a = math.radians(angle_deg)
    c, s = math.cos(a), math.sin(a)
    return pts @ np.array([[c, s], [-s, c]]) + (cx, cy)


def polygon_area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)))


def polygon_centroid(p: np.ndarray) -> tuple[float, float]:
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    a = cr.sum() / 2
    return float(((x + xn) * cr).sum() / (6 * a)), float(((y + yn) * cr).sum() / (6 * a))


def draw(rng: np.random.Generator, polygons: list[np.ndarray], size: tuple[int, int] = (256, 256),
         look: Look = Look(), shadow_offset: tuple[float, float] = (8.0, 6.0)) -> np.ndarray:
    """A grey frame: cloth, each polygon's shadow (if any), then the wooden polygons, then noise.

    Polygons are filled with their vertices rounded to pixel centres, so the
    boundary the tracer finds runs through the true vertices.
    """
    W, H = size
    img = rng.normal(look.cloth[0], look.cloth[1], (H, W))
    if look.shadow > 0:
        sh = np.zeros((H, W), np.uint8)
        for p in polygons:
            cv2.fillPoly(sh, [np.round(p + shadow_offset).astype(np.int32)], 1)
        img[sh > 0] -= look.shadow
    mask = np.zeros((H, W), np.uint8)
    for p in polygons:
        cv2.fillPoly(mask, [np.round(p).astype(np.int32)], 1)
    wood = rng.normal(look.wood[0], look.wood[1], (H, W))
    if look.grain > 0:
        yy, xx = np.mgrid[0:H, 0:W]
        phase = rng.uniform(0, 2 * math.pi)
        wood += look.grain * np.sin(0.35 * (xx + 0.3 * yy) + phase + 0.8 * np.sin(0.05 * yy))
    img[mask > 0] = wood[mask > 0]
    if look.noise > 0:
        img += rng.normal(0, look.noise, (H, W))
    return np.clip(np.round(img), 0, 255).astype(np.uint8)
