"""Reading a plan file: the inputs ``somass check`` refuses, with clear messages.

A plan is UTF-8 text of at most 1 MiB (:data:`somass.lang.limits.MAX_PLAN_BYTES`).
A binary file, bad UTF-8 or an empty file is a :class:`PlanError` naming the
file (and, for bad bytes, the line and column), never a traceback.  The file
is read through :func:`somass.boundedread.read_bounded`: a device, a FIFO or
a directory is refused by name, and no more than the limit is ever read.
"""
from __future__ import annotations

from pathlib import Path

from somass.boundedread import ReadRefused, read_bounded
from somass.lang.errors import Diagnostic, PlanError, Span
from somass.lang.limits import MAX_PLAN_BYTES

MAX_BYTES = MAX_PLAN_BYTES  #: 1 MiB (the name older callers import)


def _fail(path: str, msg: str, line: int = 1, col: int = 1) -> PlanError:
    return PlanError([Diagnostic(path, Span.at(line, col), msg)])


def decode_plan(data: bytes, path: str = "<plan>") -> str:
    """The text of a plan given as bytes, or a :class:`PlanError` saying why it is not one."""
    if len(data) > MAX_BYTES:
        return _raise(_fail(path, f"file is too large ({len(data)} bytes; a plan is at most {MAX_BYTES} bytes, 1 MiB)"))
    if b"\x00" in data:
        line = data.count(b"\n", 0, data.index(b"\x00")) + 1
        return _raise(_fail(path, "this is a binary file, not a plan (it contains NUL bytes)", line))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        before = data[: e.start]
        line = before.count(b"\n") + 1
        col = len(before[before.rfind(b"\n") + 1:].decode("utf-8", "replace")) + 1
        return _raise(_fail(path, f"not UTF-8 text: byte 0x{data[e.start]:02x} cannot be decoded", line, col))
    if text.startswith("\ufeff"):
        text = text[1:]
    if not text.strip():
        return _raise(_fail(path, "empty file: a plan needs at least one statement"))
    return text


def _raise(e: PlanError):
    raise e


def read_plan(path: str | Path) -> str:
    """Read and decode a plan file; a missing or unreadable file is a :class:`PlanError` too."""
    try:
        data = read_bounded(Path(path), MAX_BYTES, "a plan (1 MiB)")
    except ReadRefused as e:
        msg = e.message.replace("is a directory, not a file", "is a directory, not a plan file")
        raise _fail(str(path), msg) from None
    return decode_plan(data, str(path))
