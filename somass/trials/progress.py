"""The progress bar of ``somass trials`` on stderr: count, rate, verified so far, ETA (quiet without a terminal).

A run of hundreds of trials takes minutes; the user should see it move and
how it is going, but a log file or a pipe should not fill with carriage
returns, so the bar draws only when stderr is a terminal.
"""
from __future__ import annotations

import sys
import time
from typing import TextIO

#: Width of the bar itself, in characters.
BAR_WIDTH = 24
#: Least time between two redraws (s): a fast series should not spend its time drawing.
REDRAW_S = 0.2


class Progress:
    """Counts finished trials of *total*; ``stored`` were already in the database (a resumed run)."""

    def __init__(self, total: int, stored: int = 0, stream: TextIO | None = None, enabled: bool | None = None):
        self.total = total
        self.stored = stored
        self.done = 0
        self.verified = 0
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self._t0 = time.monotonic()
        self._last = 0.0

    def add(self, verified: bool) -> None:
        self.done += 1
        self.verified += int(bool(verified))
        now = time.monotonic()
        if self.enabled and (now - self._last >= REDRAW_S or self.done == self.total):
            self._last = now
            self.stream.write("\r" + self.line(now) + "\x1b[K")
            self.stream.flush()

    def line(self, now: float | None = None) -> str:
        now = time.monotonic() if now is None else now
        el = max(now - self._t0, 1e-9)
        rate = self.done / el
        left = self.total - self.done
        eta = f"{left / rate:5.0f} s" if rate > 0 and left else "    -"
        frac = self.done / self.total if self.total else 1.0
        fill = int(round(frac * BAR_WIDTH))
        bar = "#" * fill + "." * (BAR_WIDTH - fill)
        return (f"trials [{bar}] {self.done}/{self.total} {rate:5.2f}/s  verified {self.verified}/{self.done}"
                f"  ETA {eta}")

    def close(self) -> None:
        if self.enabled and self.done:
            self.stream.write("\n")
            self.stream.flush()

    @property
    def elapsed(self) -> float:
        return time.monotonic() - self._t0
