"""The ``; somass-target:`` header of a plan, and the old names of the run pipeline (thesis §4.1.3, §7.2).

The pipeline behind ``somass run`` is the package :mod:`somass.run`
(prepare → execute → score); the yaw readings are :mod:`somass.lang.vplus`.
This module re-exports the names other code imported from here (the
target-header reader is :mod:`somass.lang.target`).
"""
from __future__ import annotations

from somass.lang.target import HEADER, HeaderError, read_target_header
from somass.lang.vplus import READINGS, read_vplus, yaw_reading
from somass.run.errors import RunError
from somass.run.execute import Execution, execute

__all__ = ["HEADER", "READINGS", "Execution", "HeaderError", "RunError", "execute", "read_target_header",
           "read_vplus", "yaw_reading"]
