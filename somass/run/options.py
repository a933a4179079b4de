"""Checking a run's numeric options before anything moves (thesis §4.7: parts disturbed ±30 mm / ±15°).

A disturbance range is a number the cell must honour: finite, not negative,
and small enough that a disturbed part still lies on the table near its
nominal place.  Out of range is a named error, never a traceback from deep in
the simulator.
"""
from __future__ import annotations

import math

from somass.run.errors import RunError

#: The largest ± XY disturbance accepted, in mm: five cubes (150 mm).  The
#: thesis's tests used ±30 mm (§4.7); further than this a part leaves the
#: region its nominal location names, and may leave the table.
MAX_DISTURBANCE_MM = 150.0

#: The largest ± yaw disturbance accepted, in degrees: half a turn covers every yaw.
MAX_DISTURBANCE_DEG = 180.0


def check_disturbance(xy: float, yaw: float) -> tuple[float, float]:
    """``(± mm, ± degrees)`` as floats once they are finite and in range; else :class:`RunError` naming the option.

    ``-0`` is read as 0 (the range is a magnitude).
    """
    shown = f"--disturbance {xy!r},{yaw!r}" if not all(isinstance(v, (int, float)) for v in (xy, yaw)) \
        else f"--disturbance {xy:g},{yaw:g}"
    try:
        xy, yaw = float(xy), float(yaw)
    except (TypeError, ValueError):
        raise RunError(f"{shown}: error: the ranges must be numbers (XY mm, YAW degrees)") from None
    if not (math.isfinite(xy) and math.isfinite(yaw)):
        raise RunError(f"{shown}: error: the ranges must be finite numbers >= 0 (XY mm, YAW degrees)")
    if xy < 0 or yaw < 0:
        raise RunError(f"{shown}: error: the ranges must be finite numbers >= 0 (XY mm, YAW degrees)")
    if xy > MAX_DISTURBANCE_MM:
        raise RunError(f"{shown}: error: the XY range {xy:g} mm is more than {MAX_DISTURBANCE_MM:g} mm "
                       f"(a disturbed part would leave its nominal place)")
    if yaw > MAX_DISTURBANCE_DEG:
        raise RunError(f"{shown}: error: the YAW range {yaw:g} degrees is more than {MAX_DISTURBANCE_DEG:g} "
                       f"(half a turn covers every yaw)")
    return (abs(xy), abs(yaw))  # abs: -0.0 prints as 0, not -0
