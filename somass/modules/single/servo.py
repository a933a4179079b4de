"""The image-plane servo of ``hand-move-above``: the map T and its updates (thesis §4.4.2, equations 4.1-4.5).

``v = T m`` (4.1) maps a motion *m* of the hand in the approach plane (mm, in
the arm's base frame) to the motion *v* of its image (pixels).  Nothing here
knows where the camera is: T is estimated from what the module sees of its
own hand and improved from every move it makes (self-calibration, §4.2).

* :func:`first_estimate` is T₁ "from observing the vector between the
  fingertips, with a priori knowledge about their position in the robot
  coordinate frame" (§4.4.2): the fingertip vector is the image of the hand's
  y axis times the fingertip span; the image of the hand's x axis is at right
  angles to it, foreshortened by the sine of the camera's elevation, which the
  image of the hand's own descent of a known height tells (§4.4.1).
* :func:`update` is the rank-one correction that equation 4.4 gives:
  ``(T − Tᵢ) mᵢ = v′ᵢ − Tᵢ mᵢ``, so ``Tᵢ₊₁ = Tᵢ + (v′ᵢ − Tᵢ mᵢ) mᵢᵀ / (mᵢᵀ mᵢ)``
  (Broyden's update: the least change of Tᵢ that explains the observed move).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

NO_MOVE = 1e-9          #: mm²: a move this small says nothing about T (and would divide by ~0)


@dataclass(frozen=True)
class Elevation:
    """What the hand's descent says about the view: the camera's elevation and the image scale."""

    scale: float        #: pixels per mm at the hand (from the fingertip span)
    sin: float          #: sine of the angle between the line of sight and the table
    cos: float

    @property
    def degrees(self) -> float:
        return math.degrees(math.atan2(self.sin, self.cos))


def elevation(tip_vector: np.ndarray, span_mm: float, down: np.ndarray, drop_mm: float) -> Elevation:
    """The camera's elevation seen from the image of the fingertip span and of a descent of *drop_mm*.

    A vertical motion of 1 mm shows as ``scale·cos(elevation)`` pixels, a
    sideways one as ``scale`` pixels; so cos(elevation) = |down| / (drop·scale).
    """
    scale = float(np.linalg.norm(tip_vector)) / span_mm
    c = float(np.linalg.norm(down)) / (drop_mm * scale) if scale > 0 else 1.0
    c = min(max(c, 0.0), 1.0)
    return Elevation(scale, math.sqrt(max(0.0, 1.0 - c * c)), c)


def hand_axes(yaw_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """The hand's x and y axes in the base frame at yaw *yaw_deg* (the fingers close along y)."""
    a = math.radians(yaw_deg)
    return np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])


def first_estimate(tip_vector: np.ndarray, span_mm: float, view: Elevation, yaw_deg: float) -> np.ndarray:
    """T₁ (2×2, pixels per mm, base frame) from the fingertip vector (§4.4.2).

    *tip_vector* is right tip − left tip in the image.  The set-up puts the
    camera on the hand's −x side, "head-on to the robot fingers" within a wide
    margin (§4.4), so the hand's +y axis is the image-leftward tip: its image
    is ``−tip_vector / span``.  The image of +x is at right angles to it with
    the turn that a view from above gives (det T < 0 in image coordinates,
    y down), shortened by sin(elevation).  ``hand-move-above`` checks the sign
    on its first move.
    """
    iy = -np.asarray(tip_vector, dtype=float) / span_mm
    # perpendicular with det[ix, iy] < 0
    ix = np.array([iy[1], -iy[0]]) * view.sin
    if ix[0] * iy[1] - ix[1] * iy[0] > 0:
        ix = -ix
    ax, ay = hand_axes(yaw_deg)
    th = np.column_stack([ix, iy])            # hand frame -> image
    r = np.column_stack([ax, ay])             # hand frame -> base frame
    return th @ r.T


def update(T: np.ndarray, m: np.ndarray, observed: np.ndarray) -> np.ndarray:
    """Tᵢ₊₁ from Tᵢ, the move mᵢ made and the image motion v′ᵢ observed (equations 4.3-4.4)."""
    m = np.asarray(m, dtype=float)
    mm = float(m @ m)
    if mm < NO_MOVE:
        return T
    return T + np.outer(np.asarray(observed, dtype=float) - T @ m, m) / mm


def plane_elevation(T: np.ndarray, yaw_deg: float) -> float:
    """The camera's elevation (degrees) that T says: the foreshortening of the hand's x axis (along the line
    of sight, the hand facing the camera) against its y axis (across it), §4.4.3.

    Only as good as T is along the hand's x: a servo whose moves all went across the line of sight leaves
    that column as the first estimate, whose elevation the descent gave only roughly.
    """
    ax, ay = hand_axes(yaw_deg)
    sin_el = min(1.0, float(np.linalg.norm(T @ ax)) / max(float(np.linalg.norm(T @ ay)), NO_MOVE))
    return math.degrees(math.asin(sin_el))


def plane_direction(T: np.ndarray, image_vector: np.ndarray) -> np.ndarray:
    """The approach-plane direction (unit, base frame) whose image runs along *image_vector*."""
    d = np.linalg.solve(T, np.asarray(image_vector, dtype=float))
    n = float(np.linalg.norm(d))
    return d / n if n > 0 else d


def line_angle(a: np.ndarray, b: np.ndarray) -> float:
    """The signed angle (degrees, anticlockwise) that turns line *a* onto line *b*, in (−90, 90]."""
    ang = math.degrees(math.atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1]))
    ang = (ang + 90.0) % 180.0 - 90.0
    return 90.0 if ang == -90.0 else ang


def nearest_yaw(yaw: float, nominal: float, period: float = 90.0) -> float:
    """The representative of *yaw* modulo *period* nearest to *nominal* (a cube's faces repeat every 90°)."""
    return nominal + ((yaw - nominal + period / 2.0) % period - period / 2.0)


def visible_tip_offset(toward: np.ndarray, ax: np.ndarray, ay: np.ndarray, width: float, thickness: float) -> np.ndarray:
    """Where the centre of a fingertip's visible faces is, from the tool point (mm, base frame).

    A fingertip is a box *width* along the hand's x and *thickness* along its
    y.  Seen from the horizontal direction *toward* (unit, from the hand to the
    camera), the faces turned to the camera are the ±x face (area ∝ thickness·|cos|)
    at ±width/2 and the ±y face (area ∝ width·|sin|) at ±thickness/2; the
    image centroid of the tip is their area-weighted centre.  The servo
    places that point, not the tool point, over the target.
    """
    c = float(toward @ ax)
    s = float(toward @ ay)
    a1 = thickness * abs(c)
    a2 = 0.5 * width * abs(s)     # the turned-away side faces are lit less and partly under the threshold
    if a1 + a2 <= 0:
        return np.zeros(2)
    ox = math.copysign(width / 2.0, c) * a1 / (a1 + a2)
    oy = math.copysign(thickness, s) * a2 / (a1 + a2)   # twice the face's offset: found empirically (§7.3's way)
    return ox * ax + oy * ay
