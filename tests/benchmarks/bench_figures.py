"""Every figure, planned and built: ``somass plan`` then ``somass run`` over seeds.

For each figure in plans/shapes/ it runs ``somass plan SHAPE -o F.txt``
(prints *planned* with the number of finger gaps, or *declined* with the
planner's reasons), ``somass check F.txt``, then ``somass run F.txt --seed
N --json`` for N = 0 … seeds−1, and prints the verified count; the chair's
bundled plan (plans/chair.txt) is run too.  Two runs go in parallel.

    python tests/benchmarks/bench_figures.py [--seeds 20] [--strict-clearance] [--only cube chair]
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SOMASS = [sys.executable, "-m", "somass"]


def run(plan: Path, seed: int) -> tuple[bool, str]:
    r = subprocess.run(SOMASS + ["run", str(plan), "--seed", str(seed), "--json"], capture_output=True, text=True)
    try:
        last = json.loads(r.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        return False, (r.stderr.strip().splitlines() or ["no output"])[-1]
    why = last.get("error") or "; ".join(last.get("reasons", []) or [])
    return bool(last.get("verified")) and r.returncode == 0, why or ""


def runs(label: str, plan: Path, seeds: int, pool: ThreadPoolExecutor) -> tuple[int, int]:
    t0 = time.perf_counter()
    results = list(pool.map(lambda s: run(plan, s), range(seeds)))
    ok = sum(v for v, _ in results)
    for s, (v, why) in enumerate(results):
        if not v:
            print(f"    {label} seed {s}: NOT verified: {why}")
    print(f"  {label}: {ok}/{seeds} verified ({time.perf_counter() - t0:.0f} s wall for the runs)", flush=True)
    return ok, seeds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--strict-clearance", action="store_true", help="plan without finger gaps")
    ap.add_argument("--only", nargs="*", default=None, help="figure names (default: all of plans/shapes)")
    a = ap.parse_args()
    shapes = sorted((ROOT / "plans" / "shapes").glob("*.shape"))
    if a.only:
        shapes = [s for s in shapes if s.stem in a.only]
    total = [0, 0]
    with tempfile.TemporaryDirectory() as d, ThreadPoolExecutor(2) as pool:
        for shape in shapes:
            out = Path(d) / f"{shape.stem}.txt"
            cmd = SOMASS + ["plan", str(shape), "-o", str(out)] + (["--strict-clearance"] if a.strict_clearance else [])
            t0 = time.perf_counter()
            r = subprocess.run(cmd, capture_output=True, text=True)
            dt = time.perf_counter() - t0
            if r.returncode != 0:
                print(f"{shape.stem}: declined ({dt:.1f} s): {(r.stderr or r.stdout).strip().splitlines()[-1]}")
                continue
            print(f"{shape.stem}: planned ({dt:.1f} s): {r.stdout.strip()}", flush=True)
            chk = subprocess.run(SOMASS + ["check", str(out)], capture_output=True, text=True)
            if chk.returncode != 0:
                print(f"  {shape.stem}: somass check FAILED: {chk.stdout.strip()} {chk.stderr.strip()}")
                continue
            k, n = runs(shape.stem, out, a.seeds, pool)
            total[0] += k
            total[1] += n
        if not a.only or "chair" in a.only:
            print("plans/chair.txt (bundled):")
            runs("chair.txt", ROOT / "plans" / "chair.txt", a.seeds, pool)
    print(f"all planned figures: {total[0]}/{total[1]} verified")


if __name__ == "__main__":
    main()
