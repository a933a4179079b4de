"""Where the bundled plans, figures and cells are, and what a name on the command line means.

This is the one place that decides it (docs/architecture.md §3: ``plans/`` ships inside the
wheel as ``somass.data.plans``).  The data is found through
``importlib.resources`` inside the installed package, always: a folder called
``plans/`` in the user's working directory is never consulted implicitly, so
a user may keep their own plans under that most natural name.

A name given to any command that takes a plan, a shape or a cell means:

1. an existing file, when there is one at that path (``./my.txt``,
   ``plans/my.txt`` of the user's own);
2. else a bundled item: ``chair``, ``chair.shape``, ``plans/shapes/chair.shape``
   (the checkout's layout, so the README's commands work from any folder);
3. else an error with a did-you-mean among the bundled names (exit 2).

A bundled plan knows the figure it builds and the cell it was written for,
from ``plans/index.toml`` beside it (:func:`plan_entry`).
"""
from __future__ import annotations

import difflib
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path, PurePosixPath

#: The package the checkout's ``plans/`` folder ships as (setup.py).
BUNDLE_PACKAGE = "somass.data.plans"

#: Kinds of bundled item: the sub-folder each lives in and the suffixes a name may carry.
KINDS: dict[str, tuple[str, tuple[str, ...]]] = {
    "plan": ("", (".txt", ".plan", ".v2")),
    "shape": ("shapes", (".shape",)),
    "cell": ("cells", (".toml",)),
}

#: The cell a command uses when it is given none (a bundled name).
DEFAULT_CELL_NAME = "default"

#: The index of the bundled plans, beside them.
INDEX_FILE = "index.toml"

#: How many did-you-mean candidates an unknown name gets.
SUGGESTIONS = 3


class DataError(ValueError):
    """A name that is neither a file nor a bundled item, or a broken bundle; the message names it."""


@dataclass(frozen=True)
class Item:
    """One bundled plan, shape or cell."""

    kind: str   #: "plan", "shape" or "cell"
    name: str   #: its bundled name (the file's stem)
    path: Path  #: where it is installed
    entry: "PlanEntry | None" = None  #: for a plan, what the index says it is for

    def as_dict(self) -> dict:
        out = {"kind": self.kind, "name": self.name, "path": str(self.path)}
        if self.entry is not None:
            out.update({"shape": self.entry.shape, "cell": self.entry.cell})
        return out


@dataclass(frozen=True)
class PlanEntry:
    """What ``plans/index.toml`` says a bundled plan is for (names of bundled items, or None)."""

    shape: str | None = None
    cell: str | None = None


def bundled_root() -> Path:
    """The folder of the bundled data inside the installed package."""
    try:
        root = resources.files(BUNDLE_PACKAGE)
    except ModuleNotFoundError:
        raise DataError(f"error: the bundled data ({BUNDLE_PACKAGE}) is not installed with somass") from None
    path = Path(str(root))
    if not (path / KINDS["cell"][0]).is_dir():
        raise DataError(f"{path}: error: the bundled data is incomplete (no {KINDS['cell'][0]}/ folder)")
    return path


def _kind(kind: str) -> tuple[str, tuple[str, ...]]:
    if kind not in KINDS:
        raise ValueError(f"unknown kind of bundled data {kind!r} (one of {', '.join(KINDS)})")
    return KINDS[kind]


def items(kind: str) -> dict[str, Path]:
    """Every bundled item of *kind*, by name, sorted."""
    sub, suffixes = _kind(kind)
    folder = bundled_root() / sub if sub else bundled_root()
    found = {p.stem: p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in suffixes}
    return dict(sorted(found.items()))


def all_items() -> list[Item]:
    """Every bundled plan (with its index entry), shape and cell."""
    index = _index()
    return [Item(k, n, p, index.get(n, PlanEntry()) if k == "plan" else None)
            for k in KINDS for n, p in items(k).items()]


def _bundled_name(kind: str, name: str) -> str | None:
    """The bundled name *name* spells, if it spells one: ``chair``, ``chair.shape``, ``plans/shapes/chair.shape``."""
    sub, suffixes = _kind(kind)
    p = PurePosixPath(name.replace("\\", "/"))
    folder = PurePosixPath(*p.parts[:-1]) if len(p.parts) > 1 else PurePosixPath()
    if folder not in (PurePosixPath(), PurePosixPath("plans") / sub if sub else PurePosixPath("plans")):
        return None
    stem = p.name
    for s in suffixes:
        if stem.lower().endswith(s):
            return stem[: -len(s)]
    return stem


def lookup(kind: str, name: str) -> Path | None:
    """The bundled item *name* of *kind*, or None."""
    stem = _bundled_name(kind, name)
    return None if stem is None else items(kind).get(stem)


def resolve(kind: str, name: str | Path) -> Path:
    """What *name* means where a command takes a *kind*: an existing file, else a bundled item.

    Raises :class:`DataError` (``NAME: error: no such shape file …; did you mean …``)
    when it is neither.
    """
    name = str(name)
    p = Path(name)
    if p.is_file():
        return p
    if p.exists():  # a directory, a FIFO: not ours to reinterpret as a bundled name
        return p
    found = lookup(kind, name)
    if found is not None:
        return found
    raise DataError(unknown_message(kind, name))


def unknown_message(kind: str, name: str) -> str:
    """``NAME: error: cannot read the file: no such KIND file, and no bundled KIND of that name; did you mean …?``

    The wording of the loaders' own unreadable-file errors, so a command says
    the same whatever kind of input it could not find.
    """
    stem = _bundled_name(kind, name) or PurePosixPath(name).name
    close = difflib.get_close_matches(stem, list(items(kind)), n=SUGGESTIONS, cutoff=0.5)
    hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else \
        f" (bundled {kind}s: {', '.join(items(kind))}; see `somass data`)"
    return f"{name}: error: cannot read the file: no such {kind} file, and no bundled {kind} of that name{hint}"


def default_cell() -> Path:
    """The cell every command uses when it is given none: the bundled ``default``."""
    found = items("cell").get(DEFAULT_CELL_NAME)
    if found is None:
        raise DataError(f"{bundled_root()}: error: the bundled data has no {DEFAULT_CELL_NAME} cell")
    return found


def cell_or_default(name: str | None) -> Path:
    """*name* resolved as a cell, or the default cell when *name* is None."""
    return default_cell() if name is None else resolve("cell", name)


def _index() -> dict[str, PlanEntry]:
    path = bundled_root() / INDEX_FILE
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return {}
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise DataError(f"{path}: error: cannot read the index of the bundled plans ({exc})") from None
    out = {}
    for name, row in doc.get("plans", {}).items():
        out[name] = PlanEntry(shape=row.get("shape"), cell=row.get("cell"))
    return out


def plan_entry(path: Path) -> PlanEntry:
    """What the index says about the plan at *path*: empty unless *path* is a bundled plan."""
    try:
        resolved = path.resolve()
    except OSError:
        return PlanEntry()
    for name, p in items("plan").items():
        if p.resolve() == resolved:
            return _index().get(name, PlanEntry())
    return PlanEntry()


def show(name: str) -> tuple[Item, str]:
    """The bundled item called *name* (any kind; ``chair`` is the plan before the shape) and its text."""
    for kind in KINDS:
        found = lookup(kind, name)
        if found is not None:
            item = Item(kind, found.stem, found)
            return item, found.read_text(encoding="utf-8")
    names = sorted({i.name for i in all_items()})
    close = difflib.get_close_matches(name, names, n=SUGGESTIONS, cutoff=0.5)
    hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else "; see `somass data`"
    raise DataError(f"{name}: error: no bundled plan, shape or cell of that name{hint}")
