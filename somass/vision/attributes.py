"""Attributes of an object computed from its boundary list (thesis §8.4).

Everything here is a function of the traced boundary (x_i, y_i), as in the
thesis: the centroid of the boundary points (8.11, 8.12), the area of the
closed curve by the shoelace formula (8.13), the perimeter as the length of
the list, compactness (8.14), and the orientation and eccentricity from the
second moments of the boundary points about their mean (8.15–8.18, after
Ballard and Brown 1982, p. 255).

Two additions, because modules and users need them and they come from the
same list at no cost: the *area* centroid (the first moments of the region
the boundary encloses, by Green's theorem — the centroid ``cv2.moments``
reports), which differs from the boundary mean for shapes such as an L; and
a scale-free eccentricity √(1 − λ₂/λ₁) from the eigenvalues of the same
moment matrix.  The thesis's (8.18) is kept as ``eccentricity_thesis``; the
printed formula has 4·M₁₁ where Ballard and Brown have 4·M₁₁², and we follow
Ballard and Brown.

Angles are degrees measured from the image x axis towards +y (down), i.e.
clockwise on the screen, in (−90, 90].
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class Attributes:
    """The §8.4 attributes of one object, pixel units, x right and y down."""

    centroid: tuple[float, float]           #: centroid of the enclosed region (Green's theorem)
    boundary_centroid: tuple[float, float]  #: mean of the boundary points, (8.11, 8.12)
    area: float                             #: shoelace area of the boundary polygon (8.13)
    perimeter: int                          #: number of boundary points, n (§8.4)
    length: float                           #: Euclidean length of the closed 8-connected list
    compactness: float                      #: perimeter² / area (8.14)
    orientation_deg: float                  #: axis of the boundary's second moments (8.17)
    eccentricity: float                     #: √(1 − λ₂/λ₁) of the moment matrix, 0 (round/square) … 1 (line)
    eccentricity_thesis: float              #: ((M₂₀ − M₀₂)² + 4M₁₁²) / area, (8.18)
    bbox: tuple[int, int, int, int]         #: (x, y, w, h) of the boundary

    def as_dict(self) -> dict:
        return {
            "centroid": [round(self.centroid[0], 3), round(self.centroid[1], 3)],
            "boundary_centroid": [round(self.boundary_centroid[0], 3), round(self.boundary_centroid[1], 3)],
            "area": round(self.area, 3),
            "perimeter": self.perimeter,
            "length": round(self.length, 3),
            "compactness": round(self.compactness, 4) if math.isfinite(self.compactness) else None,
            "orientation_deg": round(self.orientation_deg, 3),
            "eccentricity": round(self.eccentricity, 4),
            "eccentricity_thesis": round(self.eccentricity_thesis, 3) if math.isfinite(self.eccentricity_thesis) else None,
            "bbox": list(self.bbox),
        }


def signed_area(boundary: np.ndarray) -> float:
    """Half the shoelace sum (8.13) without the absolute value: > 0 for the tracer's clockwise-on-screen lists."""
    x = boundary[:, 0].astype(np.float64)
    y = boundary[:, 1].astype(np.float64)
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def attributes(boundary: np.ndarray) -> Attributes:
    """The §8.4 attributes of the closed boundary list *boundary* (N×2, x, y).

    The region's moments come from ``cv2.moments`` on the polygon: for integer
    points they are the same Green's-theorem sums as the shoelace (8.13), done
    in C; the thesis's point moments (8.15–8.16) stay one numpy product.
    """
    b = np.asarray(boundary)
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] == 0:
        raise ValueError(f"a boundary is an N×2 list of points, not shape {b.shape}")
    if b.dtype == np.int32 and b.shape[0] > 1 and b.flags.c_contiguous:
        return _attributes_int(b)
    return _attributes_float(b)


def _attributes_int(b: np.ndarray) -> Attributes:
    """:func:`attributes` for the tracer's int32 lists: the same numbers with a third of the numpy calls.

    For integer points every sum of the shoelace and Green's theorem is an
    exact integer in float64, so ``cv2.moments``'s ``m00``, ``6·m10`` and
    ``6·m01`` recover the very sums the float path forms, and the centroid is
    divided out in the same order (bit-identical results).
    """
    n = b.shape[0]
    mo = cv2.moments(b)
    A2 = 2.0 * mo["m00"]                    # |twice the signed area| (8.13), exact
    sx, sy = cv2.sumElems(b.reshape(n, 1, 2))[:2]   # exact integer sums, so the mean is numpy's to the bit
    xm, ym = sx / n, sy / n
    if A2 > 1e-9:                           # region centroid by Green's theorem
        cx = round(6.0 * mo["m10"]) / (3.0 * A2)
        cy = round(6.0 * mo["m01"]) / (3.0 * A2)
    else:
        cx, cy = xm, ym
    d = np.concatenate((b[1:], b[:1]))
    d -= b
    length = float(np.sqrt(np.einsum("ij,ij->i", d, d)).sum())
    dp = b - np.array((xm, ym))             # (8.16): (x0 − x)^i (y0 − y)^j, squared, so the sign is moot
    M = (dp.T @ dp).tolist()
    return _finish(n, 0.5 * A2, (cx, cy), (xm, ym), length, M[0][0], M[1][1], M[0][1], cv2.boundingRect(b))


def _attributes_float(b: np.ndarray) -> Attributes:
    n = b.shape[0]
    p = b.astype(np.float64)
    q = np.empty_like(p)                    # the next point of each, closing the curve
    q[:-1] = p[1:]
    q[-1] = p[0]
    x, y, xn, yn = p[:, 0], p[:, 1], q[:, 0], q[:, 1]
    cross = x * yn - xn * y
    a2 = float(cross.sum())                 # twice the signed area (8.13)
    area = 0.5 * abs(a2)
    mean = p.mean(axis=0)
    xm, ym = float(mean[0]), float(mean[1])
    if abs(a2) > 1e-9:                      # region centroid by Green's theorem
        c = cross @ (p + q) / (3.0 * a2)
        cx, cy = float(c[0]), float(c[1])
    else:
        cx, cy = xm, ym
    d = q - p
    length = float(np.sqrt(np.einsum("ij,ij->i", d, d)).sum())
    dp = mean - p                           # (8.16): (x0 − x)^i (y0 − y)^j
    M = dp.T @ dp
    lo = b.min(axis=0)
    hi = b.max(axis=0)
    x0, y0 = int(lo[0]), int(lo[1])
    return _finish(n, area, (cx, cy), (xm, ym), length, float(M[0, 0]), float(M[1, 1]), float(M[0, 1]),
                   (x0, y0, int(hi[0]) - x0 + 1, int(hi[1]) - y0 + 1))


def _finish(n: int, area: float, centroid: tuple[float, float], bcentroid: tuple[float, float], length: float,
            m20: float, m02: float, m11: float, bbox: tuple[int, int, int, int]) -> Attributes:
    """Orientation (8.17) and eccentricities (8.18) from the point moments, and the record."""
    theta = 0.5 * math.degrees(math.atan2(2.0 * m11, m20 - m02))
    if theta <= -90.0:
        theta += 180.0
    disc = math.hypot(m20 - m02, 2.0 * m11)
    l1, l2 = 0.5 * (m20 + m02 + disc), 0.5 * (m20 + m02 - disc)
    ecc = math.sqrt(max(0.0, 1.0 - l2 / l1)) if l1 > 0 else 0.0
    ecc_t = ((m20 - m02) ** 2 + 4.0 * m11 * m11) / area if area > 0 else math.inf
    return Attributes(
        centroid=centroid, boundary_centroid=bcentroid, area=area, perimeter=n,
        length=float(length), compactness=(n * n / area) if area > 0 else math.inf,
        orientation_deg=theta, eccentricity=ecc, eccentricity_thesis=ecc_t, bbox=bbox,
    )
