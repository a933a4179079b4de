"""The results database: one SQLite row per trial, committed as each trial finishes (§4.1.4's counted runs).

Why SQLite (the standard library's ``sqlite3``): a single file a user can
copy, query and keep beside a paper; transactions make a row all or nothing,
so a ``kill -9`` of the parent at any moment loses only trials still in
flight, never a stored one and never half of one.  WAL mode lets a reader
(``somass trials report``) look while a run is writing.  ``synchronous =
NORMAL`` is durable against a killed process (what we test); only a power
cut may lose the last commits.

Series are kept apart by :attr:`somass.trials.spec.TrialSpec.key` (plan, cell
and figure content hashes, disturbance, faults, version): the primary key is
``(series, seed)``, so resuming skips exactly the seeds stored for the same
series.  Only the parent process writes.
"""
from __future__ import annotations

import json
import sqlite3
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

from somass.trials.outcome import outcome
from somass.trials.spec import TrialSpec

#: The schema's version, stored in the file; a file of another version is refused by name.
SCHEMA_VERSION = 1
#: How long a writer waits for another connection's lock before giving up (s).
BUSY_TIMEOUT_S = 30.0

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS series (
    key TEXT PRIMARY KEY, plan TEXT NOT NULL, plan_hash TEXT NOT NULL, cell TEXT, cell_hash TEXT NOT NULL,
    shape TEXT, shape_hash TEXT, disturbance TEXT, faults TEXT NOT NULL, yaw TEXT NOT NULL,
    version TEXT NOT NULL, created REAL NOT NULL);
CREATE TABLE IF NOT EXISTS trials (
    series TEXT NOT NULL REFERENCES series(key), seed INTEGER NOT NULL,
    plan TEXT NOT NULL, plan_hash TEXT NOT NULL, cell TEXT, cell_hash TEXT NOT NULL,
    shape TEXT, shape_hash TEXT, disturbance TEXT, faults TEXT NOT NULL,
    verified INTEGER NOT NULL, failed_line INTEGER, module TEXT, message TEXT,
    sim_time_s REAL, wall_time_s REAL, parts TEXT NOT NULL, result TEXT NOT NULL,
    version TEXT NOT NULL, finished REAL NOT NULL,
    PRIMARY KEY (series, seed));
CREATE TABLE IF NOT EXISTS experiments (
    key TEXT PRIMARY KEY, name TEXT NOT NULL, params TEXT NOT NULL, version TEXT NOT NULL, created REAL NOT NULL);
CREATE TABLE IF NOT EXISTS experiment_trials (
    experiment TEXT NOT NULL REFERENCES experiments(key), idx INTEGER NOT NULL, ok INTEGER NOT NULL,
    result TEXT NOT NULL, finished REAL NOT NULL,
    PRIMARY KEY (experiment, idx));
"""


class DatabaseError(ValueError):
    """A results file that is not one of ours, or of another schema version; the message names it."""


@dataclass(frozen=True)
class Row:
    """One stored trial, as the summary and the reports read it."""

    series: str
    seed: int
    plan: str
    cell: str | None
    faults: tuple[str, ...]
    disturbance: tuple[float, float] | None
    verified: bool
    failed_line: int | None
    module: str | None
    message: str | None
    sim_time_s: float
    wall_time_s: float
    parts: dict
    result: dict
    finished: float = 0.0


class ResultsDB:
    """The results file at *path* (created on first use)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        if not self.path.resolve().parent.is_dir():
            raise DatabaseError(f"{path}: error: no such directory")
        try:
            self._conn = sqlite3.connect(str(self.path), timeout=BUSY_TIMEOUT_S, isolation_level=None)
            self._conn.execute("PRAGMA journal_mode=WAL")
            self._conn.execute("PRAGMA synchronous=NORMAL")
            self._init()
        except sqlite3.DatabaseError as exc:
            raise DatabaseError(f"{path}: error: not a somass results database ({exc})") from None

    def _init(self) -> None:
        c = self._conn
        c.executescript("BEGIN;" + _SCHEMA + "COMMIT;")
        row = c.execute("SELECT value FROM meta WHERE name = 'schema'").fetchone()
        if row is None:
            c.execute("INSERT OR IGNORE INTO meta VALUES ('schema', ?)", (str(SCHEMA_VERSION),))
        elif row[0] != str(SCHEMA_VERSION):
            raise DatabaseError(f"{self.path}: error: results schema {row[0]}, this somass reads {SCHEMA_VERSION}")

    def close(self) -> None:
        self._conn.close()

    def __enter__(self) -> "ResultsDB":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- writing (the parent process only) --------------------------------------
    def add_series(self, spec: TrialSpec) -> None:
        self._conn.execute(
            "INSERT OR IGNORE INTO series VALUES (?,?,?,?,?,?,?,?,?,?,?,?)",
            (spec.key, spec.plan, spec.plan_hash, spec.cell, spec.cell_hash, spec.shape, spec.shape_hash,
             json.dumps(list(spec.disturbance)) if spec.disturbance else None, json.dumps(list(spec.faults)),
             spec.yaw, spec.version, time.time()))

    def add(self, spec: TrialSpec, seed: int, result: dict) -> None:
        """Store one finished trial in its own transaction: the row is all there, or not at all."""
        o = outcome(result)
        self._conn.execute(
            "INSERT OR REPLACE INTO trials VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
            (spec.key, int(seed), spec.plan, spec.plan_hash, spec.cell, spec.cell_hash, spec.shape, spec.shape_hash,
             json.dumps(list(spec.disturbance)) if spec.disturbance else None, json.dumps(list(spec.faults)),
             int(o.verified), result.get("failed_line"), o.module, o.message,
             float(result.get("sim_time_s") or 0.0), float(result.get("wall_time_s") or 0.0),
             json.dumps(result.get("parts") or {}, sort_keys=True), json.dumps(result, sort_keys=True),
             spec.version, time.time()))

    # --- experiments (somass experiment …): the same file, one row per trial ---------------
    def add_experiment(self, name: str, params: dict[str, Any], version: str) -> str:
        """Register an experiment series; its key is its name, parameters (content hashes among them) and version."""
        import hashlib

        from somass.trials.spec import HASH_DIGITS

        ident = json.dumps({"name": name, "params": params, "version": version}, sort_keys=True)
        key = hashlib.sha256(ident.encode()).hexdigest()[:HASH_DIGITS]
        self._conn.execute("INSERT OR IGNORE INTO experiments VALUES (?,?,?,?,?)",
                           (key, name, json.dumps(params, sort_keys=True), version, time.time()))
        return key

    def add_experiment_trial(self, key: str, index: int, ok: bool, result: dict) -> None:
        """Store one finished experiment trial in its own transaction."""
        self._conn.execute("INSERT OR REPLACE INTO experiment_trials VALUES (?,?,?,?,?)",
                           (key, int(index), int(bool(ok)), json.dumps(result, sort_keys=True), time.time()))

    def experiment_trials(self, key: str) -> dict[int, dict]:
        """The stored trials of an experiment series, by index."""
        cur = self._conn.execute("SELECT idx, result FROM experiment_trials WHERE experiment = ?", (key,))
        return {i: json.loads(r) for i, r in cur}

    # --- reading -------------------------------------------------------------------
    def stored_seeds(self, spec: TrialSpec) -> set[int]:
        return {r[0] for r in self._conn.execute("SELECT seed FROM trials WHERE series = ?", (spec.key,))}

    def series(self) -> list[dict[str, Any]]:
        cur = self._conn.execute("SELECT key, plan, cell, shape, disturbance, faults, yaw, version, plan_hash, "
                                 "cell_hash FROM series ORDER BY created")
        out = []
        for key, plan, cell, shape, dist, faults, yaw, version, ph, ch in cur:
            out.append({"key": key, "plan": plan, "cell": cell, "shape": shape,
                        "disturbance": json.loads(dist) if dist else None, "faults": json.loads(faults),
                        "yaw": yaw, "version": version, "plan_hash": ph, "cell_hash": ch})
        return out

    def rows(self, series: str | None = None, seeds: Iterable[int] | None = None) -> list[Row]:
        """Stored trials (of one series, and of some seeds, when given), in seed order."""
        q = ("SELECT series, seed, plan, cell, faults, disturbance, verified, failed_line, module, message, "
             "sim_time_s, wall_time_s, parts, result, finished FROM trials")
        args: tuple = ()
        if series is not None:
            q += " WHERE series = ?"
            args = (series,)
        q += " ORDER BY series, seed"
        want = set(seeds) if seeds is not None else None
        out = []
        for r in self._conn.execute(q, args):
            if want is not None and r[1] not in want:
                continue
            out.append(Row(r[0], r[1], r[2], r[3], tuple(json.loads(r[4])), tuple(json.loads(r[5])) if r[5] else None,
                           bool(r[6]), r[7], r[8], r[9], r[10], r[11], json.loads(r[12]), json.loads(r[13]), r[14]))
        return out
