"""Benchmark: ``somass trials`` on the sensorless chair — sequential, process pool, Dask LocalCluster.

Prints trials per second of each engine, the pool's speed-up over the same
trials run one after another in one process (goal: >= 1.8x from 2 workers),
Dask's ratio against the pool, and the peak memory (RSS) of the parent and
of the largest worker (goal: parent <= 150 MB).  Each engine runs in a fresh
process (``--mode``), so one engine's memory is not charged to another; the
load average before and after is printed, since the machine may be shared.

    python tests/benchmarks/bench_trials.py [-n 200] [--workers 2] [--skip-dask]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _mode(mode: str, n: int, workers: int, db: str) -> None:
    """Run one engine in this process through the CLI; print one JSON line of figures."""
    from somass.cli import cli

    args = ["trials", "chair", "--seeds", f"0:{n}", "--db", db, "--json"]
    args += ["--workers", "1"] if mode == "serial" else ["--workers", str(workers)]
    if mode == "dask":
        args += ["--dask", "local"]
    t0 = time.perf_counter()
    try:
        cli.main(args, standalone_mode=False)
    except SystemExit as exc:
        if exc.code not in (0, None):
            raise
    el = time.perf_counter() - t0
    me = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    print("BENCH " + json.dumps({"mode": mode, "n": n, "elapsed_s": el, "parent_mb": me, "worker_mb": kids}))


def _spawn(mode: str, n: int, workers: int) -> dict:
    with tempfile.TemporaryDirectory() as d:
        db = str(Path(d) / "t.sqlite")
        load0 = os.getloadavg()[0]
        p = subprocess.run([sys.executable, __file__, "--mode", mode, "-n", str(n), "--workers", str(workers),
                            "--db", db], capture_output=True, text=True)
        load1 = os.getloadavg()[0]
    if p.returncode != 0:
        raise SystemExit(f"{mode} failed:\n{p.stderr[-2000:]}")
    line = [x for x in p.stdout.splitlines() if x.startswith("BENCH ")][-1]
    out = json.loads(line[6:])
    summary = json.loads([x for x in p.stdout.splitlines() if x.startswith("{")][-1])
    out.update(load_before=load0, load_after=load1, verified=summary["verified"])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=200, help="trials per engine (default 200)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--skip-dask", action="store_true")
    ap.add_argument("--mode", choices=["serial", "pool", "dask"], help=argparse.SUPPRESS)
    ap.add_argument("--db", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.mode:
        _mode(a.mode, a.n, a.workers, a.db)
        return
    print(f"bench_trials: {a.n} sensorless chair trials per engine, {a.workers} workers, "
          f"{os.cpu_count()} cores; load average {os.getloadavg()}")
    res = {}
    for mode in ("serial", "pool") + (() if a.skip_dask else ("dask",)):
        r = _spawn(mode, a.n, a.workers)
        res[mode] = r
        print(f"{mode:6}: {r['n'] / r['elapsed_s']:6.2f} trials/s ({r['elapsed_s']:.1f} s, {r['verified']}/{r['n']} "
              f"verified); parent peak {r['parent_mb']:.0f} MB, largest worker {r['worker_mb']:.0f} MB; "
              f"load {r['load_before']:.1f} -> {r['load_after']:.1f}")
    s, p = res["serial"], res["pool"]
    print(f"pool vs sequential: {s['elapsed_s'] / p['elapsed_s']:.2f}x (goal >= 1.8x from 2 workers)")
    if "dask" in res:
        print(f"dask vs pool: {p['elapsed_s'] / res['dask']['elapsed_s']:.2f}x (below 1: the pool is faster)")
    print(f"parent peak memory (pool): {p['parent_mb']:.0f} MB (goal <= 150 MB)")


if __name__ == "__main__":
    main()
