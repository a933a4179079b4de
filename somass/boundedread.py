"""Reading a user's file without letting it read us: a size limit, and regular files only.

Plans, shapes, cell files and target headers are written by hand and by
program, and a path can name anything: ``/dev/zero`` never ends, a FIFO
blocks forever, a sparse file claims a gigabyte.  Every loader reads through
:func:`read_bounded`, which

* looks at the path before opening it (``stat``) and refuses a directory, a
  device, a FIFO or a socket by name;
* opens it with ``O_NONBLOCK`` (so a FIFO swapped in after the ``stat``
  cannot block the open) and checks again on the open descriptor;
* reads at most *limit* + 1 bytes, so a file that grows, or lies about its
  size, still costs no more than the limit.

A leaf module: it imports only the standard library, so every loader may use
it.  The limits themselves are named in :mod:`somass.lang.limits` and listed
in ``docs/limits.md``.
"""
from __future__ import annotations

import errno
import os
import stat

#: Bytes asked of the operating system per read (the whole of a small file at once).
CHUNK = 1 << 16


class ReadRefused(ValueError):
    """A file that is not read: missing, not a regular file, too large, or unreadable.

    ``message`` says why without the path; ``str()`` is ``PATH: error: message``.
    """

    def __init__(self, path: str, message: str):
        self.path, self.message = path, message
        super().__init__(f"{path}: error: {message}")


def _kind(mode: int) -> str | None:
    """What a non-regular file is, in words; None for a regular file."""
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "is a directory, not a file"
    if stat.S_ISCHR(mode):
        return "is a character device, not a file"
    if stat.S_ISBLK(mode):
        return "is a block device, not a file"
    if stat.S_ISFIFO(mode):
        return "is a named pipe (FIFO), not a file"
    if stat.S_ISSOCK(mode):
        return "is a socket, not a file"
    return "is not a regular file"


def _too_large(size: int | None, limit: int, what: str) -> str:
    have = f"{size} bytes" if size is not None else f"more than {limit} bytes"
    return f"file is too large ({have}; {what} is at most {limit} bytes)"


def read_bounded(path: str | os.PathLike, limit: int, what: str = "the file") -> bytes:
    """The bytes of the regular file *path*, at most *limit* of them, or :class:`ReadRefused`.

    *what* names the kind of input in the too-large message (``"a plan"``).
    """
    name = str(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise ReadRefused(name, "no such file") from None
    except NotADirectoryError:
        raise ReadRefused(name, "no such file (a part of the path is not a directory)") from None
    except OSError as e:
        raise ReadRefused(name, f"cannot read: {e.strerror or e}") from None
    kind = _kind(st.st_mode)
    if kind:
        raise ReadRefused(name, kind)
    if st.st_size > limit:
        raise ReadRefused(name, _too_large(st.st_size, limit, what))
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(path, flags)
    except OSError as e:
        if e.errno == errno.EISDIR:
            raise ReadRefused(name, "is a directory, not a file") from None
        raise ReadRefused(name, f"cannot read: {e.strerror or e}") from None
    try:
        kind = _kind(os.fstat(fd).st_mode)
        if kind:  # the path was swapped for something else after the stat
            raise ReadRefused(name, kind)
        chunks, got = [], 0
        while got <= limit:
            try:
                b = os.read(fd, min(CHUNK, limit + 1 - got))
            except BlockingIOError:
                raise ReadRefused(name, "would block: not a regular file") from None
            if not b:
                break
            chunks.append(b)
            got += len(b)
    except OSError as e:
        raise ReadRefused(name, f"cannot read: {e.strerror or e}") from None
    finally:
        os.close(fd)
    if got > limit:
        raise ReadRefused(name, _too_large(None, limit, what))
    return b"".join(chunks)


def read_bounded_text(path: str | os.PathLike, limit: int, what: str = "the file") -> str:
    """:func:`read_bounded`, decoded as UTF-8 (a leading byte-order mark dropped); bad bytes are refused by offset."""
    data = read_bounded(path, limit, what)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise ReadRefused(str(path), f"not UTF-8 text: byte 0x{data[e.start]:02x} at line {line} cannot be decoded") \
            from None
    return text[1:] if text.startswith("\ufeff") else text

