"""Finding the example plans: ``plans/`` in the current folder, else the copy bundled with somass.

A non-editable install ships the checkout's ``plans/`` folder as
``somass/data/plans`` (setup.py), so ``somass check`` with no argument works
from anywhere.
"""
from __future__ import annotations

from pathlib import Path


def bundled_plans_dir() -> Path | None:
    here = Path(__file__).resolve().parents[1]  # the somass package
    for cand in (here / "data" / "plans", here.parent / "plans"):
        if (cand / "cells").is_dir():
            return cand
    return None


def plans_dir(cwd: Path | None = None) -> Path:
    """``./plans`` if it exists, else the bundled copy (else ``./plans``, which the caller reports missing)."""
    local = (cwd / "plans") if cwd is not None else Path("plans")
    if local.is_dir():
        return local
    return bundled_plans_dir() or local


PLAN_SUFFIXES = (".txt", ".plan", ".v2")


def plan_files(root: Path) -> list[Path]:
    """Every plan under *root* (``*.txt``, ``*.plan``, ``*.v2``), sorted; cells and shapes are not plans."""
    return sorted(p for p in root.rglob("*") if p.is_file() and p.suffix.lower() in PLAN_SUFFIXES)


def collect_plans(paths: list[str] | tuple[str, ...], cwd: Path | None = None) -> tuple[list[Path], list[str]]:
    """The plan files named by *paths* (directories are searched); with no paths, every plan under plans/.

    Returns (files, missing): *missing* lists the paths that do not exist.
    """
    if not paths:
        root = plans_dir(cwd)
        return (plan_files(root), []) if root.is_dir() else ([], [str(root)])
    files: list[Path] = []
    missing: list[str] = []
    for p in paths:
        path = Path(p)
        if path.is_dir():
            files += plan_files(path)
        elif path.exists():
            files.append(path)
        else:
            missing.append(p)
    return files, missing
