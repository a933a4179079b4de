"""Physics speed against real time while sweeping seven parts (goal >= 100x).

Builds the default cell, then runs zpatget (thesis figure 4-6) on each of the
seven parts in turn, with the thesis's §4.7 disturbances, and prints the
simulated time, the wall time and their ratio, plus the raw physics rate.

    python tests/benchmarks/bench_physics.py [--seeds 3]
"""
from __future__ import annotations

import argparse
import time

from sim.cell import build
from somass.context import Context
from somass.geometry import Transform
from somass.modules import sensorless as m
from somass.data import default_cell

RZ = Transform.rz
SWEEPS = {"b1": (RZ(90), -0.5, 1.5, RZ(0), -0.5, 0.5), "b2": (RZ(90), -0.5, 2.5, RZ(0), -0.5, 0.5),
          "b3": (RZ(90), -1.5, 1.5, RZ(0), -0.5, 0.5), "b4": (RZ(90), -1.5, 0.5, RZ(0), -1.5, 0.5),
          "b5": (RZ(90), -1.5, 0.5, RZ(0), -1.5, 0.5), "b6": (RZ(90), -0.5, 1.5, RZ(0), -0.5, 0.5),
          "b7": (RZ(90), -1.5, 0.5, RZ(0), -0.5, 1.5)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args()
    tot_sim = tot_wall = 0.0
    steps = 0
    for seed in range(args.seeds):
        c = build(default_cell(), seed, disturbance=(30.0, 15.0), cameras=False)
        ctx = Context(c.devices)
        w = c.world
        n0 = w.space.current_time_step
        calls = {"n": 0}
        orig = w.space.step

        def counted(dt, orig=orig):
            calls["n"] += 1
            orig(dt)

        w.space.step = counted  # type: ignore[method-assign]
        t0 = time.perf_counter()
        for name, a in SWEEPS.items():
            m.zpatget(ctx, c.locations[f"{name}.get"], *a)
        wall = time.perf_counter() - t0
        tot_sim += w.now
        tot_wall += wall
        steps += calls["n"]
        del n0
        print(f"seed {seed}: swept 7 parts, sim {w.now:7.2f} s, wall {wall:6.3f} s, {w.now / wall:6.1f}x real time, "
              f"{calls['n']} pymunk steps")
    print(f"total: sim {tot_sim:.1f} s, wall {tot_wall:.2f} s, {tot_sim / tot_wall:.1f}x real time "
          f"(goal >= 100x); {steps / tot_wall:.0f} pymunk steps per wall second")


if __name__ == "__main__":
    main()
