"""Every figure by reach, on each cell: verified k of n over a seed range (issue 12; thesis §4.7, §4.8).

For each figure in plans/shapes/ and each cell it plans the figure with
``somass plan SHAPE --acquire reach [--cell C]`` and runs ``somass trials run
PLAN --shape FIGURE --seeds A:B [--cell C] --json``, then prints, per figure
and cell, verified k/n with the 95 % Wilson interval and the failures by
module and assumption with their seeds; then the total per cell.  A figure
the planner declines is printed as declined (and counted as 0 of n).

Diagnose on seeds 0-999, report on 1000-1199 (brief-common.md).

    python tests/benchmarks/bench_figures_reach.py [--seeds 1000:1020] [--cells default reach]
        [--only chair cube] [--workers 2] [--db /tmp/figures-reach.sqlite]
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SOMASS = [sys.executable, "-m", "somass"]


def seed_range(text: str) -> tuple[int, int]:
    a, _, b = text.partition(":")
    lo, hi = int(a), int(b)
    if hi <= lo:
        raise argparse.ArgumentTypeError(f"empty seed range {text!r}")
    return lo, hi


def series(figure: str, cell: str, seeds: tuple[int, int], workers: int, db: str, d: Path) -> tuple[int, int, dict]:
    """(verified, n, the trials' JSON summary) of *figure* by reach on *cell*; n = 0 if it did not plan."""
    plan = d / f"{figure}-{cell}.txt"
    cell_args = ["--cell", cell]
    r = subprocess.run(SOMASS + ["plan", str(ROOT / "plans/shapes" / f"{figure}.shape"), "--acquire", "reach",
                                 "-o", str(plan)] + cell_args, capture_output=True, text=True)
    if r.returncode != 0:
        why = (r.stderr or r.stdout).strip().splitlines()
        return 0, 0, {"error": f"declined: {why[-1] if why else r.returncode}"}
    r = subprocess.run(SOMASS + ["trials", "run", str(plan), "--shape", figure, "--seeds", f"{seeds[0]}:{seeds[1]}",
                                 "--workers", str(workers), "--db", db, "--json"] + cell_args,
                       capture_output=True, text=True)
    try:
        s = json.loads(r.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        tail = (r.stderr.strip().splitlines() or ["no output"])[-1]
        return 0, 0, {"error": f"trials did not finish (exit {r.returncode}): {tail}"}
    return int(s["verified"]), int(s["n"]), s


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=seed_range, default=(1000, 1020), help="A:B, seeds A to B-1 (default 1000:1020)")
    ap.add_argument("--cells", nargs="+", default=["default", "reach"], help="bundled cell names or cell files")
    ap.add_argument("--only", nargs="*", default=None, help="figure names (default: all of plans/shapes)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--db", default=None, help="results database (default: a temporary one; give one to resume)")
    a = ap.parse_args()
    figures = sorted(p.stem for p in (ROOT / "plans" / "shapes").glob("*.shape"))
    if a.only:
        figures = [f for f in figures if f in a.only]
    print(f"every figure by reach, seeds {a.seeds[0]}-{a.seeds[1] - 1}, parts disturbed as the cell says")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        db = a.db or str(d / "figures-reach.sqlite")
        for cell in a.cells:
            total = [0, 0]
            for fig in figures:
                t0 = time.perf_counter()
                k, n, s = series(fig, cell, a.seeds, a.workers, db, d)
                total[0] += k
                total[1] += n if n else a.seeds[1] - a.seeds[0]
                if "error" in s:
                    print(f"  {cell:<8} {fig:<8} {s['error']}", flush=True)
                    continue
                lo, hi = s["interval"]
                print(f"  {cell:<8} {fig:<8} {k:>3}/{n:<3} verified  (95 % {100 * lo:.1f}-{100 * hi:.1f} %; "
                      f"median wall {s.get('wall_time_s_median')} s; {time.perf_counter() - t0:.0f} s for the series)",
                      flush=True)
                for g in s.get("failures", []):
                    print(f"      {g['module']}: {g['assumption']}  x{g['count']}  seeds {g['seeds']}")
            pct = 100.0 * total[0] / total[1] if total[1] else 0.0
            print(f"  {cell:<8} {'all':<8} {total[0]:>3}/{total[1]:<3} verified ({pct:.1f} %)", flush=True)


if __name__ == "__main__":
    main()
