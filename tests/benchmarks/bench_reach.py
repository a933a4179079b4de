"""Benchmark: one reach, and one vision-guided chair assembly (goal ≤ 5 s for the chair).

Run:  python tests/benchmarks/bench_reach.py [TRIALS] [SEED]

Prints, for TRIALS reaches on the §4.7 set-up (sim.reach_setup), the wall
time, the simulated time and the frames the camera grabbed (full frames and
windows alike) per reach; then the wall and simulated time of
``somass plan plans/shapes/chair.shape --acquire reach`` run with
``somass run --seed SEED``.
"""
from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

from click.testing import CliRunner

from sim.reach_setup import trial
from somass.cli import cli
from somass.context import Context
from somass.modules.single.reach import reach_run
from somass.data import default_cell

ROOT = Path(__file__).resolve().parents[2]


def one_reach(seed: int, part: str) -> tuple[float, float, int]:
    sc, _ = trial(default_cell(), seed, part)
    t0 = time.perf_counter()
    reach_run(Context(sc.devices), sc.devices.locations[f"{part}.get"])
    return time.perf_counter() - t0, sc.devices.clock.now, sc.devices.camera_named().grabs


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 7
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 4
    parts = [f"b{k}" for k in range(1, 8)]
    walls, sims, frames = [], [], []
    for i in range(n):
        w, s, f = one_reach(1000 + i, parts[i % 7])
        walls.append(w), sims.append(s), frames.append(f)
    print(f"reach (§4.7 set-up, {n} trials): wall {statistics.mean(walls):.2f} s mean, {max(walls):.2f} s max; "
          f"simulated {statistics.mean(sims):.1f} s; frames {statistics.mean(frames):.0f} per reach "
          f"({min(frames)}-{max(frames)})")
    with tempfile.TemporaryDirectory() as tmp:
        plan = Path(tmp) / "chair-reach.txt"
        r = CliRunner().invoke(cli, ["plan", str(ROOT / "plans/shapes/chair.shape"), "--acquire", "reach", "-o", str(plan)])
        if r.exit_code:
            print(r.output)
            raise SystemExit(1)
        t0 = time.perf_counter()
        r = CliRunner().invoke(cli, ["run", str(plan), "--seed", str(seed)])
        wall = time.perf_counter() - t0
        last = [ln for ln in r.output.splitlines() if ln.startswith("sim time")]
        verdict = [ln for ln in r.output.splitlines() if "verified" in ln.lower()]
        print(f"chair by reach, seed {seed}: wall {wall:.2f} s (goal 5 s); {last[-1] if last else ''}; "
              f"{verdict[-1] if verdict else 'exit ' + str(r.exit_code)}")


if __name__ == "__main__":
    main()
