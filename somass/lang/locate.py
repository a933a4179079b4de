"""Collecting plan files for ``somass check``: the paths given, else the bundled plans.

Where the bundled data is, and what a bare name means, is decided in
:mod:`somass.data` alone; this module only walks folders.  A ``plans/``
folder in the working directory is never consulted implicitly.
"""
from __future__ import annotations

from pathlib import Path


def bundled_plans_dir() -> Path:
    """The bundled data's folder (see :func:`somass.data.bundled_root`)."""
    from somass.data import bundled_root

    return bundled_root()


def plans_dir(cwd: Path | None = None) -> Path:
    """The bundled data's folder, whatever the working directory (*cwd* is ignored, kept for callers)."""
    return bundled_plans_dir()


PLAN_SUFFIXES = (".txt", ".plan", ".v2")


def plan_files(root: Path) -> list[Path]:
    """Every plan under *root* (``*.txt``, ``*.plan``, ``*.v2``), sorted; cells and shapes are not plans."""
    return sorted(p for p in root.rglob("*") if p.is_file() and p.suffix.lower() in PLAN_SUFFIXES)


def collect_plans(paths: list[str] | tuple[str, ...], cwd: Path | None = None) -> tuple[list[Path], list[str]]:
    """The plan files named by *paths* (directories are searched); with no paths, every bundled plan.

    A path that does not exist may name a bundled plan (``plan56``, ``chair.txt``).
    Returns (files, missing): *missing* holds a message for each name that is
    neither (with a did-you-mean).
    """
    from somass.data import lookup, unknown_message

    if not paths:
        return plan_files(bundled_plans_dir()), []
    files: list[Path] = []
    missing: list[str] = []
    for p in paths:
        path = Path(p)
        if path.is_dir():
            files += plan_files(path)
        elif path.exists():
            files.append(path)
        elif (found := lookup("plan", p)) is not None:
            files.append(found)
        else:
            missing.append(unknown_message("plan", p))
    return files, missing
