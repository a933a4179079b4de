"""The physical constants of a simulated cell, as frozen values (docs/architecture.md §6).

They come from the cell file's ``[physics]``, ``[hand]``, ``[edge]`` and
``[regrasp_table]`` tables (``sim.cellfile``; the hand's and edge's nominal
sizes and the regrasp table through the nominal cell of ``somass.cellfile``);
the defaults here are the SOMASS cell of thesis §4.1.3 and §4.3.  Lengths in mm, masses in kg, time in s.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Physics:
    step: float = 0.008        #: fixed physics step (s): 0.64 mm at the 80 mm/s sweeps (a 47th of a cube)
    coarse: int = 10           #: steps taken at once while nothing can touch anything
    mu_table: float = 0.4      #: wood on the black cloth
    #: The gear joint's torque limit is μ·m·g times this lever (mm).  A pushed part
    #: slides on its whole face, so a small torque turns it while it slides (the
    #: limit surface of Mason's pushing mechanics): a short lever lets a sweep
    #: square a part up against the edge, as figure 4-6 needs.
    spin_lever: float = 3.0
    mu_part: float = 0.3       #: wood on wood (between parts, and against the edge)
    mu_finger: float = 0.1     #: the smooth white fingertips: a pushed cube slides along them (the snap)
    gravity: float = 9810.0    #: mm/s²
    density: float = 0.7e-6    #: kg/mm³ (hardwood)
    iterations: int = 20
    level: float = 30.0        #: height of one contact level (the nominal cube)


@dataclass(frozen=True)
class HandGeometry:
    """The Adept's hand: a black palm, two fingers with white tips, a coloured marker (§4.3, §4.5).

    The tool point is midway between the fingertips at their mid height.  The
    jaws close along the hand's y axis, which is also the wrist-pitch axis, so
    pitching a held part turns it about the line through the fingertips.
    """

    open_width: float = 60.0       #: jaw opening when open (mm between the inner faces): the fingers stay within the next cell
    finger_speed: float = 100.0    #: mm/s each finger (pneumatic)
    finger_thickness: float = 8.0  #: along the jaw axis
    finger_width: float = 20.0     #: across the jaw axis
    finger_length: float = 70.0    #: from the tip to the palm
    tip_length: float = 16.0       #: the white part, centred on the tool point
    palm: tuple[float, float, float] = (40.0, 110.0, 40.0)
    marker: tuple[float, float, float] = (24.0, 24.0, 10.0)


@dataclass(frozen=True)
class EdgeGeometry:
    """SOMASS's straight wooden edge (figure 4-6), hanging from the hand.

    Lowered, it rides on the table (sprung: its bottom is ``clearance`` above
    the cloth whatever the hand's height, as long as the hand is lower than
    ``stroke``), so it pushes only the bottom layer of cubes (those on the table), as
    ``docs/module-arguments.md`` says ``zpatget``'s extents assume.
    """

    fitted: bool = True
    length: float = 160.0      #: along the hand's y axis
    thickness: float = 10.0    #: along the hand's x axis: the pushing direction
    height: float = 20.0
    clearance: float = 1.0
    stroke: float = 200.0      #: the hand must be below this height for the edge to reach the table
    lifted: float = 60.0       #: lifted, its bottom is this far above the tool point's lowest reach


@dataclass(frozen=True)
class RegraspTable:
    """The small table parts are regrasped on (§4.1.3): a raised square top."""

    x: float = 260.0
    y: float = 120.0
    height: float = 60.0
    size: tuple[float, float] = (50.0, 50.0)
