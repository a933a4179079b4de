"""An experiment's results database, when it has one: the trials stored so far, and each new one as it finishes.

``vision-assembly`` and ``stack-two-blocks`` both run their trials on the trials engine and may keep them
in a SQLite results database (``--db``), so that a stopped run resumes and running only what is missing
gives the same report.  This is that part of both, once; without a database it keeps nothing.
"""
from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from somass.trials.db import ResultsDB


class CommandError(Exception):
    """A failure of the experiment as a whole (not of one trial); *code* is the exit status."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


class Stored:
    """The stored trials of one experiment (its name and parameters, this version of the project)."""

    def __init__(self, store: ResultsDB | None = None, key: str = ""):
        self._store, self._key = store, key

    def trials(self, n: int) -> dict[int, dict[str, Any]]:
        """Trial index -> stored data, for the indices below *n*; empty without a database."""
        if self._store is None:
            return {}
        return {i: d for i, d in self._store.experiment_trials(self._key).items() if i < n}

    def add(self, index: int, verified: bool, data: Mapping[str, Any]) -> None:
        """Store one finished trial (nothing without a database)."""
        if self._store is not None:
            self._store.add_experiment_trial(self._key, index, verified, dict(data))


@contextmanager
def stored(db: str | None, name: str, params: Mapping[str, Any], cell_path: str) -> Iterator[Stored]:
    """Open *db* (or nothing) for experiment *name* with *params* and the cell file's content hash.

    A database that cannot be opened is the experiment's error (exit 2); it is closed however the run ends.
    """
    from somass.trials.db import DatabaseError, ResultsDB
    from somass.trials.spec import content_hash, project_version

    if db is None:
        yield Stored()
        return
    try:
        store = ResultsDB(db)
    except DatabaseError as exc:
        raise CommandError(str(exc), 2) from None
    try:
        key = store.add_experiment(name, {**params, "cell_hash": content_hash(Path(cell_path))}, project_version())
        yield Stored(store, key)
    finally:
        store.close()
