"""What the interpreter hands every behavioural module it calls.

A module sees the cell's devices and nominal constants (``cube``, ``gap``),
and can write to the run's log.  Nothing else: no world state (thesis §3.3).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from somass.devices import Cell


@dataclass
class Context:
    cell: Cell
    log: Callable[[str], None] = field(default=lambda msg: None)

    @property
    def cube(self) -> float:
        """The nominal cube size in mm (the planner's unit)."""
        return float(self.cell.constants.get("cube", 30.0))

    @property
    def gap(self) -> float:
        return float(self.cell.constants.get("gap", 2.0))
