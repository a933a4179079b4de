"""Moving the stereo head in small steps while keeping the target in view (thesis §7.5, appendix A).

Appendix A's ``head-horizontal``, and ``head-vertical`` and ``head-zoom``
"similar":

    head-horizontal( x )
      head-centre
      repeat
        head-move( dx )   ;; dx is small step in x direction
        head-centre
      until head had moved x

"The assumption about moving the camera head is that the step size is small
enough to allow the object to remain in the view all the time" (§7.5).  The
step is therefore the module's to keep small: it starts at ``STEP`` and is
halved when a step shifted the target by more than ``SHIFT_MAX`` pixels
(grown by half below ``SHIFT_MIN``); zooming, the target does not shift but
grows, and the step is kept so it grows by ``GROWTH_MIN``–``GROWTH_MAX`` a
step.  Each step is a plain translation along the head's own axes
(``head-move``); the re-centring after it turns the head, so it travels round
the target on the "somewhat elliptical path" of §6.4.  "Had moved x" is
counted in what the head was told (the Adept is precise, §6.2): no distance to
anything is measured.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from somass.modules.active.head_centre import Centred
from somass.modules.active.head_design import (GROWTH_MAX, GROWTH_MIN, MAX_STEPS, SHIFT_MAX, SHIFT_MIN, STEP,
                                               STEP_RANGE)
from somass.registry import ModuleFailure


@dataclass(frozen=True)
class Stepped:
    """What a stepping motion did: mm moved (signed, as told), the steps, and the last centring."""

    moved: float
    steps: int
    centred: Centred


def _clamp(step: float) -> float:
    return float(min(max(step, STEP_RANGE[0]), STEP_RANGE[1]))


def by_shift(step: float, before: Centred, after: Centred) -> float:
    """The next sideways step: halved if the last shifted the target more than SHIFT_MAX px, grown below SHIFT_MIN."""
    shift = math.hypot(*after.first)
    if shift > SHIFT_MAX:
        return _clamp(step / 2.0)
    if shift < SHIFT_MIN:
        return _clamp(step * 1.5)
    return step


def by_growth(step: float, before: Centred, after: Centred) -> float:
    """The next step along the sight: halved if the target grew more than GROWTH_MAX (linearly), grown below GROWTH_MIN."""
    a0, a1 = before.look.area(), after.look.area()
    if a0 <= 0.0 or a1 <= 0.0:
        return step
    growth = abs(math.sqrt(a1 / a0) - 1.0)
    if growth > GROWTH_MAX:
        return _clamp(step / 2.0)
    if growth < GROWTH_MIN:
        return _clamp(step * 1.5)
    return step


def step_along(ctx, name: str, axis: tuple[float, float, float], total: float,
               adapt: Callable[[float, Centred, Centred], float], first: float = STEP) -> Stepped:
    """Move *total* mm along the head's *axis* (a unit vector in its own axes) in small steps, re-centring after each.

    *name* is the module that fails if the head refuses a step (a camera
    would meet the table) or the steps run out.
    """
    ax = np.asarray(axis, dtype=float)
    c = ctx.call("head-centre")
    moved, steps, step = 0.0, 0, float(first)
    sign = 1.0 if total >= 0 else -1.0
    while abs(total - moved) > 1e-6:
        if steps == MAX_STEPS:
            raise ModuleFailure(name, f"moved only {moved:.0f} of {total:.0f} mm in {MAX_STEPS} steps")
        d = sign * min(step, abs(total - moved))
        try:
            ctx.call("head-move", *(float(v) for v in ax * d))
        except ValueError as exc:
            raise ModuleFailure(name, f"the head refuses the step after {moved:.0f} of {total:.0f} mm ({exc})") from None
        moved += d
        steps += 1
        after = ctx.call("head-centre")
        step = adapt(step, c, after)
        c = after
    return Stepped(moved, steps, c)
