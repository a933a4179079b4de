"""The shape attractor: aligning one set of line segments onto another (thesis §8.6, after Harris 1992).

Harris's algorithm aligns two sets of edges "despite the presence of
significant distortion and missing or extraneous line segments" by
iteratively translating, rotating (and dilating) the *mobile* set onto the
*target* set (§8.6).  Every mobile segment i is compared with every target
segment j; a line is p(t) = p₁ + t·p₂, t ∈ [0, 1] (8.24), and their
divergence

    δ² = ∫₀¹ |p(t) − q(t)|² dt = |r|² + |s|²/3 + r·s,   r = p₁ − q₁, s = p₂ − q₂   (8.25, 8.26)

feeds the closeness weight

    w = (|p₂| + |q₂|) · exp(ρ (C cos θ − K δ²))                                      (8.27)

with θ the angle between them, C = 5 and K = 0.001 in pixel units.  Each
iteration moves the mobile set by the weighted mean of the vectors between
segment centres (8.28) and turns it, about its centroid, by the weighted mean
of the rotations that would make each pair parallel (8.29).  The length ρ′
of that mean rotation vector is the next iteration's ρ: it starts near zero,
where every weight is just the sum of the lengths and the step only aligns
the centroids, and grows as the pairs agree, sharpening the weights.

Our reading of (8.29): the rotation applied is ρ′·θ′ — the mean rotation
vector's angle scaled by its length — which is what makes the first step "no
overall rotation" and lets rotation grow with agreement.  Segments from the
tracer are oriented (object on the right), so by default cos θ is signed and
a segment is not attracted to the opposite side of a part; ``oriented=False``
treats them as undirected lines.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Alignment:
    """The similarity transform x′ = s·R(θ)·x + t that the attractor found (image pixels, y down)."""

    angle_deg: float                 #: rotation, degrees from +x towards +y (clockwise on the screen)
    scale: float                     #: dilation (1 when ``dilate`` is off)
    translation: tuple[float, float] #: t, applied after the rotation about the origin
    iterations: int
    rho: float                       #: the final ρ (agreement of the pairings, 0 … 1)

    @property
    def matrix(self) -> np.ndarray:
        """2×3 affine matrix [sR | t] (as ``cv2.warpAffine`` takes it)."""
        c, s = math.cos(math.radians(self.angle_deg)), math.sin(math.radians(self.angle_deg))
        k = self.scale
        return np.array([[k * c, -k * s, self.translation[0]], [k * s, k * c, self.translation[1]]])

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Map N×2 points (or N×4 segments) by the transform."""
        p = np.asarray(points, dtype=np.float64)
        m = self.matrix
        if p.shape[-1] == 4:
            return np.concatenate([self.apply(p[:, :2]), self.apply(p[:, 2:])], axis=1)
        return p @ m[:, :2].T + m[:, 2]

    def displacement(self, point: tuple[float, float]) -> tuple[float, float]:
        """How far the transform moves *point*: the translation a module servos by (``hand-move-above-approximate``)."""
        q = self.apply(np.array([point], dtype=np.float64))[0]
        return float(q[0] - point[0]), float(q[1] - point[1])


def segments(items) -> np.ndarray:
    """An N×4 float array (x₀, y₀, x₁, y₁) from segments, :class:`~somass.vision.corners.Edge` objects or pairs of points."""
    rows = []
    for it in items:
        if hasattr(it, "start") and hasattr(it, "end"):
            rows.append((*it.start, *it.end))
        else:
            a = np.asarray(it, dtype=np.float64).ravel()
            if a.size != 4:
                raise ValueError(f"a segment is (x0, y0, x1, y1), not {it!r}")
            rows.append(tuple(a))
    return np.asarray(rows, dtype=np.float64).reshape(-1, 4)


def closeness(mobile: np.ndarray, target: np.ndarray, rho: float, C: float = 5.0, K: float = 0.001,
              oriented: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Weights w_ij (8.27), and per pair the centre-to-centre vector and the parallelising angle.

    Returns:
        (w, v, theta): m×n weights, m×n×2 vectors (8.28) and m×n angles in radians (8.29).
    """
    p1, p2 = mobile[:, None, :2], mobile[:, None, 2:] - mobile[:, None, :2]
    q1, q2 = target[None, :, :2], target[None, :, 2:] - target[None, :, :2]
    q1 = np.broadcast_to(q1, (mobile.shape[0],) + q1.shape[1:]).copy()
    q2 = np.broadcast_to(q2, (mobile.shape[0],) + q2.shape[1:]).copy()
    lp = np.hypot(p2[..., 0], p2[..., 1])
    lq = np.hypot(q2[..., 0], q2[..., 1])
    dot = (p2 * q2).sum(-1)
    if not oriented:
        flip = dot < 0
        q1[flip] = q1[flip] + q2[flip]
        q2[flip] = -q2[flip]
        dot = np.abs(dot)
    r = p1 - q1
    s = p2 - q2
    delta2 = (r * r).sum(-1) + (s * s).sum(-1) / 3.0 + (r * s).sum(-1)     # (8.26)
    cos = dot / np.maximum(lp * lq, 1e-12)
    expo = rho * (C * cos - K * delta2)
    w = (lp + lq) * np.exp(expo - expo.max())                               # (8.27), rescaled
    v = (q1 + 0.5 * q2) - (p1 + 0.5 * p2)                                   # centre to centre
    cross = p2[..., 0] * q2[..., 1] - p2[..., 1] * q2[..., 0]
    theta = np.arctan2(cross, dot)                                          # turns p₂ onto q₂
    return w, v, theta


def attract(mobile, target, iterations: int = 50, C: float = 5.0, K: float = 0.001, rho0: float = 0.01,
            dilate: bool = False, oriented: bool = True, tol: float = 1e-3) -> Alignment:
    """Align the *mobile* segments onto the *target* segments (§8.6).

    Args:
        mobile, target: N×4 arrays (x₀, y₀, x₁, y₁) or anything :func:`segments` takes.
        iterations: at most this many steps.
        C, K: the constants of (8.27); the thesis used C = 5, K = 0.001 for pixels.
        rho0: ρ for the first iteration, "close to zero".
        dilate: also estimate a scale (the "dilating" of Harris's algorithm).
        oriented: segments have a direction (tracer edges do).
        tol: stop when a step moves less than *tol* pixels and turns less than *tol* degrees.

    Returns:
        the accumulated :class:`Alignment` mapping the mobile set onto the target.
    """
    m0 = segments(mobile)
    t = segments(target)
    if m0.shape[0] == 0 or t.shape[0] == 0:
        raise ValueError("the shape attractor needs at least one mobile and one target segment")
    A = np.eye(3)
    cur = m0.copy()
    rho = rho0
    done = 0
    for it in range(1, iterations + 1):
        w, v, theta = closeness(cur, t, rho, C, K, oriented)
        W = w.sum()
        vt = (w[..., None] * v).sum((0, 1)) / W                                # (8.28)
        cs = np.array([(w * np.cos(theta)).sum(), (w * np.sin(theta)).sum()]) / W  # (8.29)
        rnext = float(np.hypot(*cs))
        ang = rnext * math.atan2(cs[1], cs[0])
        k = 1.0
        if dilate:
            lp = np.hypot(cur[:, 2] - cur[:, 0], cur[:, 3] - cur[:, 1])[:, None]
            lq = np.hypot(t[:, 2] - t[:, 0], t[:, 3] - t[:, 1])[None, :]
            k = math.exp(rnext * float((w * np.log(np.maximum(lq, 1e-9) / np.maximum(lp, 1e-9))).sum() / W))
        lens = np.hypot(cur[:, 2] - cur[:, 0], cur[:, 3] - cur[:, 1])
        mids = 0.5 * (cur[:, :2] + cur[:, 2:])
        c = (lens[:, None] * mids).sum(0) / max(lens.sum(), 1e-12)          # centroid of the mobile set
        ca, sa = math.cos(ang), math.sin(ang)
        R = k * np.array([[ca, -sa], [sa, ca]])
        cn = c + vt
        step = np.eye(3)
        step[:2, :2] = R
        step[:2, 2] = cn - R @ c
        A = step @ A
        cur = np.concatenate([cur[:, :2] @ R.T + step[:2, 2], cur[:, 2:] @ R.T + step[:2, 2]], axis=1)
        rho = max(rnext, rho0)
        done = it
        if float(np.hypot(*vt)) < tol and abs(math.degrees(ang)) < tol and abs(k - 1) < tol:
            break
    scale = float(math.hypot(A[0, 0], A[1, 0]))
    return Alignment(angle_deg=math.degrees(math.atan2(A[1, 0], A[0, 0])), scale=scale,
                     translation=(float(A[0, 2]), float(A[1, 2])), iterations=done, rho=float(rho))
