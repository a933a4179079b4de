"""Where things are in a plan, and the one error type the language front end raises.

Every diagnostic carries its source span, so a message can point at the line
and column (docs/architecture.md §4, §10): ``FILE:LINE:COL: error: message``, then the
source line and a caret.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Span:
    """A region of a plan: 1-based line and column, end inclusive of the last character's column + 1."""

    line: int
    col: int
    end_line: int
    end_col: int

    @staticmethod
    def at(line: int, col: int, width: int = 1) -> "Span":
        return Span(line, col, line, col + max(width, 1))


@dataclass(frozen=True)
class Diagnostic:
    """One problem found in a plan."""

    path: str
    span: Span
    message: str
    source_line: str = ""
    severity: str = "error"

    def format(self) -> str:
        """``FILE:LINE:COL: error: message``, then the source line and a caret under the column."""
        head = f"{self.path}:{self.span.line}:{self.span.col}: {self.severity}: {self.message}"
        if not self.source_line:
            return head
        text = self.source_line.rstrip("\r\n").expandtabs(1)
        width = 1
        if self.span.end_line == self.span.line and self.span.end_col > self.span.col:
            width = self.span.end_col - self.span.col
        width = max(1, min(width, len(text) - self.span.col + 1, 60))
        col = self.span.col
        if len(text) > 120:  # show a window of a very long line around the column
            start = max(0, col - 60)
            text = ("…" if start else "") + text[start:start + 120] + ("…" if start + 120 < len(text) else "")
            col = col - start + (1 if start else 0)
        caret = " " * (col - 1) + "^" + "~" * (width - 1)
        return f"{head}\n    {text}\n    {caret}"

    def as_dict(self) -> dict:
        return {"path": self.path, "line": self.span.line, "col": self.span.col,
                "end_line": self.span.end_line, "end_col": self.span.end_col,
                "severity": self.severity, "message": self.message}


class PlanError(Exception):
    """A plan could not be read, parsed or checked.  Carries every diagnostic found."""

    def __init__(self, diagnostics: list[Diagnostic] | tuple[Diagnostic, ...]):
        self.diagnostics = tuple(diagnostics)
        super().__init__("\n".join(d.format() for d in self.diagnostics) or "plan error")

    @property
    def first(self) -> Diagnostic:
        return self.diagnostics[0]
