"""The one error a cell file can raise, wherever it is read (docs/architecture.md §6, §10).

Every command that takes a cell (``check``, ``run``, ``plan``, ``render``,
``experiment``) prints the same words for the same mistake::

    plans/cells/x.toml:12:1: error: field parts.b4.get: expected 4 numbers [x, y, z, yaw] (or 3, yaw 0; mm and degrees), got [260.0]

The line and column are those of the offending key (or of the table it
belongs in, when the key is missing); :mod:`somass.cellfile.locate` finds
them, since ``tomllib`` gives no positions.
"""
from __future__ import annotations


class CellFileError(ValueError):
    """A cell file that cannot be used: ``PATH:LINE:COL: error: field F: message``.

    ``path``, ``line``, ``col`` (1-based; 0 when no line applies, e.g. the
    file cannot be read), ``field`` (dotted, or None) and ``message`` are kept
    for callers that re-wrap it (the checker's diagnostics).
    """

    def __init__(self, path: str, message: str, field: str | None = None, line: int = 0, col: int = 0):
        self.path, self.message, self.field, self.line, self.col = str(path), message, field, line, col
        super().__init__(self.format())

    @property
    def detail(self) -> str:
        """The message with its field, without the place: ``field cube: expected a number``."""
        return (f"field {self.field}: " if self.field else "") + self.message

    def format(self) -> str:
        where = f"{self.path}:{self.line}:{self.col}:" if self.line else f"{self.path}:"
        return f"{where} error: {self.detail}"
