"""What a series of trials is: the plan, the cell, the figure, the conditions — and their content hashes (§4.1.4).

A trial is one ``somass run`` of a plan with one seed.  A series of trials is
everything that is the same for all its seeds: the plan, the cell and the
figure (by their *content*, so renaming a file does not split a series and
editing one does), the disturbance, the faults, the yaw reading and the
project version.  Its :attr:`TrialSpec.key` keeps series apart in one
results database and lets a second ``somass trials`` resume the first.

Faults are carried as their canonical spec strings; only ``sim`` parses them.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any


#: Hex digits kept of a sha256: enough to tell files and series apart, short enough to read in a table.
HASH_DIGITS = 16


class SpecError(ValueError):
    """A plan, cell or shape that cannot be found or read; the message names it."""


def content_hash(path: Path) -> str:
    """sha256 of the file's bytes (the first :data:`HASH_DIGITS` hex digits)."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise SpecError(f"{path}: error: cannot read ({exc.strerror})") from None
    return hashlib.sha256(data).hexdigest()[:HASH_DIGITS]


#: The packages whose code a trial's outcome depends on: the modules and the simulated cell beside them.
CODE_PACKAGES = ("somass", "sim")


def project_version() -> str:
    """The installed somass version and a hash of its code, e.g. ``0.5.0+code.1a2b3c4d5e6f7a8b``.

    Recorded with every trial and part of every series' key, so that a
    ``--db`` run resumed after the modules or the cell changed starts a new
    series instead of mixing the old code's outcomes with the new's: a
    package version alone does not change while a checkout is being worked on.
    The hash covers the ``.py``, ``.lark`` and bundled data files of the
    ``somass`` and ``sim`` packages (found on disk beside this one; ``sim`` is
    read, never imported, so the seam holds), by relative path and bytes.
    """
    from importlib.metadata import PackageNotFoundError, version

    try:
        number = version("somass")
    except PackageNotFoundError:
        number = "unknown"
    return f"{number}+code.{code_hash(Path(__file__).resolve().parents[2])}"


def code_hash(root: Path) -> str:
    """sha256 over every source and data file of :data:`CODE_PACKAGES` under ``root`` (path, then bytes)."""
    digest = hashlib.sha256()
    for package in CODE_PACKAGES:
        files = sorted(f for f in (root / package).rglob("*")
                       if f.is_file() and f.suffix in {".py", ".lark", ".toml", ".txt", ".shape"}
                       and "__pycache__" not in f.parts)
        for f in files:
            digest.update(f.relative_to(root).as_posix().encode() + b"\0")
            digest.update(f.read_bytes() + b"\0")
    return digest.hexdigest()[:HASH_DIGITS]


@dataclass(frozen=True)
class TrialSpec:
    """Everything a series of trials shares.  ``plan``/``cell``/``shape`` are as the user wrote them.

    ``cell`` is None for the default cell and ``shape`` None for the plan's
    own target header; the hashes are of the files those names resolve to.
    """

    plan: str
    cell: str | None
    shape: str | None
    disturbance: tuple[float, float] | None
    faults: tuple[str, ...]
    yaw: str
    plan_hash: str
    cell_hash: str
    shape_hash: str | None
    version: str

    @staticmethod
    def make(plan: str, cell: str | None = None, shape: str | None = None,
             disturbance: tuple[float, float] | None = None, faults: tuple[str, ...] = (),
             yaw: str = "auto") -> "TrialSpec":
        """Prepare the run as ``somass run`` would (so a bad plan is refused before any trial) and hash its files.

        The figure's hash is of the cells the score will use, wherever they
        came from (``--shape``, the plan's header, the bundled plan's index).
        Raises the run's ``RunError`` (a ValueError) naming what is wrong.
        """
        from somass.run import prepare

        prepared = prepare(plan, cell=cell, shape=shape, yaw=yaw, disturbance=disturbance)
        figure = prepared.shape_cells if prepared.shape_cells is not None else (prepared.header or {}).get("figure")
        shape_hash = None if figure is None else hashlib.sha256(
            json.dumps([list(c) for c in figure]).encode()).hexdigest()[:HASH_DIGITS]
        dist = None if prepared.disturbance is None else tuple(float(v) for v in prepared.disturbance)
        return TrialSpec(plan, cell, shape, dist, tuple(faults), yaw, content_hash(prepared.plan_path),
                         content_hash(prepared.cell_path), shape_hash, project_version())

    @property
    def key(self) -> str:
        """The series' identity: hashes, conditions and version, not the names they were spelled with."""
        ident = {"plan": self.plan_hash, "cell": self.cell_hash, "shape": self.shape_hash,
                 "disturbance": list(self.disturbance) if self.disturbance else None,
                 "faults": list(self.faults), "yaw": self.yaw, "version": self.version}
        return hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest()[:HASH_DIGITS]

    def as_dict(self) -> dict[str, Any]:
        """JSON-able, and what a worker needs to run a trial (the trial function takes this dict)."""
        d = asdict(self)
        d["disturbance"] = list(self.disturbance) if self.disturbance else None
        d["faults"] = list(self.faults)
        return d

    def run_command(self, seed: int) -> str:
        """The ``somass run`` command that reproduces one trial."""
        import shlex

        parts = ["somass", "run", shlex.quote(self.plan), "--seed", str(seed)]
        if self.cell:
            parts += ["--cell", shlex.quote(self.cell)]
        if self.shape:
            parts += ["--shape", shlex.quote(self.shape)]
        if self.disturbance:
            parts += ["--disturbance", f"{self.disturbance[0]:g},{self.disturbance[1]:g}"]
        if self.yaw != "auto":
            parts += ["--yaw", self.yaw]
        for f in self.faults:
            parts += ["--fault", shlex.quote(f)]
        return " ".join(parts)


def parse_seeds(text: str) -> range:
    """``A:B`` (B excluded, as Python's ranges) or a single seed ``K``; raises ValueError with the reason."""
    t = text.strip()
    a, sep, b = t.partition(":")
    try:
        lo = int(a)
        hi = int(b) if sep else lo + 1
    except ValueError:
        raise ValueError(f"{text!r}: write A:B (seeds A to B-1, whole numbers), e.g. 0:200") from None
    if lo < 0 or hi <= lo:
        raise ValueError(f"{text!r}: need 0 <= A < B")
    return range(lo, hi)
