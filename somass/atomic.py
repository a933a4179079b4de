"""Writing an output file all at once, or not at all: the one helper every command uses.

A user's plan, trace, picture or video is either the old file or the whole
new one, never half of either: the data goes to a temporary file in the same
folder, is flushed to disk (``fsync``), and is renamed over the target with
``os.replace`` (atomic on POSIX and Windows).  The result gets the mode a
plain ``open(path, "w")`` would have given it, ``0o666 & ~umask``, not the
``0o600`` of :func:`tempfile.mkstemp`.

A missing parent folder is refused by name (:class:`OutputError`), never
created: an output path with a typo in its folder should not grow a tree.
"""
from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import IO, Iterator

#: The mode ``open()`` asks for when it creates a file, before the umask.
CREATE_MODE = 0o666

#: Prefix of the temporary files, so a crash leaves something recognisable.
TEMP_PREFIX = ".somass-"


class OutputError(OSError):
    """An output that cannot be written; ``str()`` is ``PATH: error: …``."""

    def __init__(self, path: str | Path, message: str):
        super().__init__(f"{path}: error: {message}")
        self.path = str(path)


def umask_mode() -> int:
    """``0o666 & ~umask``: the mode a new file gets from ``open()``."""
    mask = os.umask(0)
    os.umask(mask)
    return CREATE_MODE & ~mask


def check_parent(path: str | Path) -> Path:
    """*path* made absolute, once its folder exists; else :class:`OutputError` naming the folder."""
    target = Path(path).absolute()
    if target.is_dir():
        raise OutputError(path, "is a directory")
    if not target.parent.is_dir():
        raise OutputError(path, f"no such directory: {target.parent}")
    return target


def check_directory(path: str | Path) -> Path:
    """An output *directory* (``--frames DIR``): it may be new, but its parent must exist."""
    target = Path(path).absolute()
    if target.exists() and not target.is_dir():
        raise OutputError(path, "exists and is not a directory")
    if not target.parent.is_dir():
        raise OutputError(path, f"no such directory: {target.parent}")
    return target


@contextlib.contextmanager
def atomic_path(path: str | Path, suffix: str = "") -> Iterator[Path]:
    """A temporary path beside *path*, renamed over it when the block ends without an exception.

    For writers that want a file name (OpenCV's ``imwrite``, ``VideoWriter``,
    matplotlib's ``savefig``); keep *suffix* so they pick the right format.
    On an exception the temporary file is removed and *path* is untouched.
    """
    target = check_parent(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=TEMP_PREFIX, suffix=suffix or target.suffix, dir=str(target.parent))
    except OSError as exc:
        raise OutputError(path, f"cannot write: {exc.strerror or exc}") from None
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        commit(tmp_path, target)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp_path.unlink()
        raise


def commit(tmp: Path, target: Path) -> None:
    """fsync *tmp*, give it the umask's mode, and rename it over *target*."""
    try:
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.chmod(tmp, umask_mode())
        os.replace(tmp, target)
    except OSError as exc:
        raise OutputError(target, f"cannot write: {exc.strerror or exc}") from None


@contextlib.contextmanager
def atomic_open(path: str | Path, mode: str = "w", encoding: str | None = "utf-8") -> Iterator[IO]:
    """An open file whose contents replace *path* when the block ends without an exception."""
    binary = "b" in mode
    with atomic_path(path) as tmp:
        with open(tmp, mode, encoding=None if binary else encoding) as fh:
            yield fh


def write_text(path: str | Path, text: str) -> None:
    """Replace *path* with *text* (UTF-8), atomically, with the umask's mode."""
    with atomic_open(path, "w") as fh:
        fh.write(text)


def write_bytes(path: str | Path, data: bytes) -> None:
    """Replace *path* with *data*, atomically, with the umask's mode."""
    with atomic_open(path, "wb") as fh:
        fh.write(data)
