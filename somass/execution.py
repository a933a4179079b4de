"""The ``; somass-target:`` header of a plan, and the old names of the run pipeline (thesis §4.1.3, §7.2).

The pipeline behind ``somass run`` is the package :mod:`somass.run`
(prepare → execute → score); the yaw readings are :mod:`somass.lang.vplus`.
This module keeps the target-header reader and re-exports the names other
code imported from here.
"""
from __future__ import annotations

import json
import re

from somass.lang.vplus import READINGS, read_vplus, yaw_reading
from somass.run.errors import RunError
from somass.run.execute import Execution, execute

__all__ = ["HEADER", "READINGS", "Execution", "HeaderError", "RunError", "execute", "read_target_header",
           "read_vplus", "yaw_reading"]

HEADER = re.compile(r"^\s*;\s*somass-target:\s*(.*)$", re.IGNORECASE)


class HeaderError(ValueError):
    """A ``; somass-target:`` header that is not a JSON object; names the line."""


def read_target_header(text: str, path: str = "<plan>") -> tuple[dict | None, int | None]:
    """The plan's target header (``; somass-target: {...}``) and its line, or (None, None)."""
    for n, line in enumerate(text.splitlines(), start=1):
        m = HEADER.match(line)
        if m:
            try:
                data = json.loads(m.group(1))
            except json.JSONDecodeError as exc:
                raise HeaderError(f"{path}:{n}:{exc.colno + m.start(1)}: error: the somass-target header "
                                  f"is not valid JSON ({exc.msg})") from None
            if not isinstance(data, dict):
                raise HeaderError(f"{path}:{n}:1: error: the somass-target header must be a JSON object")
            return data, n
    return None, None
