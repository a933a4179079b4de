"""Bounded progress output: every line of a short run, a summary now and then of a runaway one.

A plan may loop (``WHILE 1 DO … END``) until the interpreter's statement
limit (a million) stops it; one printed row per statement would be a million
rows.  :class:`BoundedLines` passes the first :data:`FIRST_LINES` rows
through and then one summary row every :data:`SUMMARY_EVERY` statements, so
the output of any run stays a few thousand lines at most, and every run the
project ships (tens of lines) prints exactly as before.
"""
from __future__ import annotations

from typing import Callable

from somass.run.execute import LineRecord
from somass.run.prepare import PreparedRun
from somass.run.text import header_lines, line_row

#: Progress rows printed one per statement before summarising (the bundled plans run 35–60 statements).
FIRST_LINES = 1000

#: After that, one summary row per this many statements (a million-statement runaway: 20 rows).
SUMMARY_EVERY = 50_000


class BoundedLines:
    """A :class:`~somass.run.pipeline.Progress` that prints rows through *echo*, bounded."""

    def __init__(self, echo: Callable[[str], None], first: int = FIRST_LINES, every: int = SUMMARY_EVERY):
        self.echo, self.first, self.every = echo, first, every
        self.count = 0

    def started(self, prepared: PreparedRun) -> None:
        for row in header_lines(prepared):
            self.echo(row)

    def line(self, record: LineRecord) -> None:
        self.count += 1
        if self.count <= self.first:
            self.echo(line_row(record))
        elif self.count == self.first + 1:
            self.echo(f"     … {self.first} statements shown; from here one summary row "
                      f"every {self.every} statements")
        elif (self.count - self.first) % self.every == 0:
            sim = record.sim_time_s if record.sim_time_s is not None else float("nan")
            self.echo(f"     … {self.count} statements executed; now at line {record.line}, "
                      f"sim {sim:.2f} s, wall {record.wall_time_s:.2f} s")

    def finish(self) -> list[str]:
        """A closing row when rows were left out (none for a run that printed them all)."""
        if self.count <= self.first:
            return []
        return [f"     … {self.count} statements executed in all, {self.count - self.first} not shown one by one"]
