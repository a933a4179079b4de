"""Benchmark: `somass plan plans/shapes/chair.shape` as a whole process (goal <= 0.3 s).

Runs the command N times as a fresh process (`python -m somass plan …`,
bypassing any shell shim) and prints the best and median wall time and the
process's CPU time (user + system, from os.wait4), so a loaded machine's
scheduling delay can be told apart from the work.  Also prints the planner's
in-process time for every figure in plans/shapes/.

Run:  python tests/benchmarks/bench_plan.py [--repeat N]
"""
from __future__ import annotations

import argparse
import glob
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def run_once(args: list[str]) -> tuple[float, float]:
    t = time.perf_counter()
    p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{' '.join(args)} failed")
    return wall, usage.ru_utime + usage.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=11)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "chair.txt")
        cmd = [sys.executable, "-m", "somass", "plan", "plans/shapes/chair.shape", "-o", out]
        base = [sys.executable, "-c", "pass"]
        runs = [run_once(cmd) for _ in range(a.repeat)]
        bare = [run_once(base) for _ in range(a.repeat)]
    walls, cpus = [r[0] for r in runs], [r[1] for r in runs]
    print(f"somass plan plans/shapes/chair.shape (process): best {min(walls) * 1e3:6.1f} ms, "
          f"median {statistics.median(walls) * 1e3:6.1f} ms wall; CPU best {min(cpus) * 1e3:6.1f} ms   goal <= 300 ms")
    print(f"python -c pass (process):                      best {min(r[0] for r in bare) * 1e3:6.1f} ms wall; "
          f"CPU best {min(r[1] for r in bare) * 1e3:6.1f} ms")

    from somass.planner.cellfile import default_cell_path, load_planner_cell
    from somass.planner.plan import plan_figure
    from somass.planner.shape import load_shape

    os.chdir(ROOT)
    cell = load_planner_cell(default_cell_path())
    for f in sorted(glob.glob(str(ROOT / "plans" / "shapes" / "*.shape"))):
        t = time.perf_counter()
        res = plan_figure(load_shape(f), cell)
        dt = time.perf_counter() - t
        what = "plan" if res.plan else "declined"
        print(f"  {Path(f).stem:8s} {what:8s} {dt * 1e3:8.1f} ms  {res.explain()}")


if __name__ == "__main__":
    main()
