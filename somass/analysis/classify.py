"""Figure 7-4's classification: ground visual routines, ground motions, and non-ground modules by family (§7.7).

"The modules can be classified into *ground* (not containing other modules)
and *non ground*.  Almost all *ground* modules belong to one of two groups:
visual routines and robot motion routines" (§7.7).  Which group a ground
module belongs to is read from its coupling: a visual routine only perceives,
a motion acts blind.  SOMASS's sensorless modules are ground too (they
contain no other module) but belong to neither group; the thesis's figure
leaves them out, and here they are a group of their own.
"""
from __future__ import annotations

from dataclasses import dataclass

from somass.analysis.hierarchy import children
from somass.analysis.thesis import FIG_7_4_MOTIONS, FIG_7_4_NON_GROUND, FIG_7_4_VISUAL
from somass.registry import Registry

VISUAL = "ground: visual routines"
MOTIONS = "ground: hand and head motions"
OTHER_GROUND = "ground: other"


@dataclass(frozen=True)
class Classified:
    """A module's group, and what figure 7-4 says of it (empty when the figure does not list it)."""

    name: str
    group: str
    family: str
    thesis: str


def _thesis_group(name: str) -> str:
    if name in FIG_7_4_VISUAL:
        return VISUAL
    if name in FIG_7_4_MOTIONS:
        return MOTIONS
    for program, names in FIG_7_4_NON_GROUND.items():
        if name in names:
            return f"non-ground: {program}"
    return ""


def group(spec, ground: bool) -> str:
    if not ground:
        return f"non-ground: {spec.family}"
    kind = spec.coupling.kind if spec.coupling is not None else ""
    if kind == "perception":
        return VISUAL
    if kind == "blind" and spec.family != "somass":
        return MOTIONS
    return OTHER_GROUND if spec.family != "somass" else "ground: SOMASS sensorless modules"


def classify(registry: Registry) -> tuple[Classified, ...]:
    """Every registered module's group, beside figure 7-4's."""
    kids = children(registry)
    return tuple(Classified(s.name, group(s, not kids[s.name]), s.family, _thesis_group(s.name)) for s in registry)
