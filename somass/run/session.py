"""What the run pipeline needs from the composition root: a session on a cell, opened per seed (docs/architecture.md §2).

``somass/run/`` never imports the simulator.  ``somass/cli.py`` hands it an
:class:`OpenSession` callable (``somass.cli.open_session``) that builds the
cell for a seed and returns a :class:`Session`: the devices for the modules,
and, for the user and never for a module, the score against the target, the
world's events and the parts' pieces.
"""
from __future__ import annotations

from typing import Any, Protocol

from somass.devices import Cell


class Session(Protocol):
    """One built cell for one run."""

    @property
    def devices(self) -> Cell: ...

    def score(self) -> dict | None:
        """The assembly against the target (None without a target)."""

    def events(self) -> list[dict]:
        """The world's events (``{"time_s", "kind", "part", "where", "detail"}``)."""

    def pieces(self) -> dict[str, str]:
        """Each part's piece name (for the table the user reads)."""

    def measures(self) -> dict[str, float | None]:
        """Truth measured during the run beyond the score (chapter 6: the gap before release); may be absent."""

    def close(self) -> None:
        """Finish the recordings (frames, video)."""


class OpenSession(Protocol):
    """Builds the session for a run; raises ``ValueError`` (with the message to print) for a bad cell or target."""

    def __call__(self, cell: str | None, seed: int, header: dict | None, shape_cells: Any, frames: str | None,
                 video: str | None, fps: float, **options: Any) -> Session: ...
