"""Chapter 6's stack of two blocks over seeds (thesis §6.9): how often, how well, and how fast per stack.

Runs the experiment's trial (``somass.experiments.stack_two_blocks.run_one``) on each seed and prints, per
stack, whether it verified, the stacking error and yaw, the gap at the visual stop and at release, the
moves per goal, and the wall, CPU and simulated seconds; then the means beside the goals of issue 14
(stacking error ≤ 1.5 mm mean, gap < 1 mm every run, ≥ 99 % verified, one stack ≤ 10 s wall).
Benchmarks are not tests: this prints figures.  Report seeds are 1000 on.

Run: ``python tests/benchmarks/bench_stack_two_blocks.py [-n 10] [--seed 1000] [--view-gap tilt|edges]``.
"""
from __future__ import annotations

import argparse

import numpy as np

from sim.active_score import trial
from somass.experiments import stack_two_blocks as st

CELL = "plans/cells/active.toml"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("-n", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--view-gap", default="tilt", choices=sorted(st.VIEW_GAP))
    a = ap.parse_args()
    rows = []
    print(f"{'seed':>5} {'ok':>3} {'err mm':>7} {'yaw':>5} {'stop gap':>8} {'gap':>6} {'moves':>5} "
          f"{'wall s':>6} {'cpu s':>6} {'sim s':>6}  failure")
    for k in range(a.n):
        t = trial(CELL, a.seed + k)
        r = st.run_one(k, st.ActiveSetup(t.devices, t.occluded, t.releases, t.stops, t.score), a.view_gap)
        rows.append(r)

        def f(v, w=6, d=2):
            return f"{v:{w}.{d}f}" if v is not None else f"{'?':>{w}}"
        moves = np.mean([m for _, m in r.goals]) if r.goals else None
        print(f"{a.seed + k:>5} {'yes' if r.verified else 'no':>3} {f(r.position_error, 7)} {f(r.orientation_error, 5, 1)} "
              f"{f(r.stop_gap, 8)} {f(r.gap)} {f(moves, 5, 1)} {r.wall_s:6.1f} {r.cpu_s:6.1f} {r.sim_s:6.0f}  "
              f"{r.failure or ''}")
    ok = [r for r in rows if r.verified]
    err = [r.position_error for r in ok if r.position_error is not None]
    gaps = [r.gap for r in rows if r.gap is not None]
    print(f"\nverified {len(ok)}/{len(rows)} (goal >= 99 %); stacking error mean "
          f"{np.mean(err) if err else float('nan'):.2f} mm (goal <= 1.5); gap at release max "
          f"{max(gaps) if gaps else float('nan'):.2f} mm (goal < 1); wall per stack mean "
          f"{np.mean([r.wall_s for r in rows]):.1f} s, CPU {np.mean([r.cpu_s for r in rows]):.1f} s (goal <= 10 s wall)")
    full = st.median(r.cpu_full_ms for r in rows)
    win = st.median(r.cpu_window_ms for r in rows)
    if full and win:
        print(f"CPU of one look's image processing (rendering excluded), median: full frame {full:.2f} ms "
              f"({1000 / full:.0f} Hz), 40x40 window {win:.3f} ms ({1000 / win:.0f} Hz); the thesis: 8 Hz and 12.5 Hz, "
              f"processing-bound (§6.9); our simulated rates are the grabber's 25 Hz and 400 Hz")


if __name__ == "__main__":
    main()
