"""The stereo head's ground motions on the active cell over seeds (thesis §6.4, §7.5): how often, how well, how fast.

For each seed: from the drawn start, ``head-centre``, ``head-horizontal(±120)``
(the sign alternating with the seed), ``head-vertical(60)``,
``head-zoom(200)``, ``head-vertical(-120)``; after each, from the truth, how
far the head's line of sight passes from the blocks' midpoint.  Prints each
motion's successes, its turns or steps, the miss (mean and largest), and the
sim and CPU time, then the frame costs.  Benchmarks are not tests: this
prints figures.  Report seeds are 1000 on (docs/active.md "The cell").

Run: ``python tests/benchmarks/bench_active_head.py [-n 40] [--seed 1000]``.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from sim.cell import build
from somass.context import Context
from somass.geometry import Transform
from somass.registry import ModuleFailure

CELL = "plans/cells/active.toml"


def miss(aim, point) -> float:
    p, s = np.asarray(aim.position), aim.sight
    d = np.asarray(point) - p
    return float(np.linalg.norm(d - (d @ s) * s))


def run(seed: int) -> list[tuple[str, bool, int, float, float, float, str]]:
    c = build(CELL, seed)
    c.devices.hand.move_to(Transform.xyz_rz(-250.0, 250.0, 300.0, 90.0))   # the hand out of the way
    c.devices.hand.wait()
    ctx = Context(c.devices)
    head = c.devices.heads["adept"]
    mid = np.mean([(p.x, p.y, p.z) for p in c.world.parts.values()], axis=0)
    sign = 1.0 if seed % 2 == 0 else -1.0
    rows = []
    for name, args in (("head-centre", ()), ("head-horizontal", (120.0 * sign,)), ("head-vertical", (60.0,)),
                       ("head-zoom", (200.0,)), ("head-vertical", (-120.0,))):
        t0, s0 = time.process_time(), c.world.now
        try:
            r = ctx.call(name, *args)
            ok, n, why = True, int(getattr(r, "moves", getattr(r, "steps", 0))), ""
        except (ModuleFailure, ValueError) as exc:
            ok, n, why = False, 0, str(exc)
        label = name + (f"({args[0]:+.0f})" if args else "")
        rows.append((label, ok, n, miss(head.truth, mid), c.world.now - s0,
                     time.process_time() - t0, why))
        if not ok:
            break
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=40)
    ap.add_argument("--seed", type=int, default=1000)
    a = ap.parse_args()
    by: dict[str, list] = {}
    fails = []
    for seed in range(a.seed, a.seed + a.n):
        for name, ok, n, m, sim, cpu, why in run(seed):
            key = "head-horizontal(±120)" if "horizontal" in name else name
            by.setdefault(key, []).append((ok, n, m, sim, cpu))
            if not ok:
                fails.append((seed, why))
    print(f"seeds {a.seed}-{a.seed + a.n - 1} on {CELL}")
    print(f"{'motion':24s} {'ok':>7} {'turns/steps':>11} {'miss mean':>9} {'miss max':>8} {'sim s':>6} {'CPU s':>6}")
    for key, rs in by.items():
        okr = [r for r in rs if r[0]]
        m = [r[2] for r in okr] or [float("nan")]
        print(f"{key:24s} {len(okr):3d}/{len(rs):<3d} {np.mean([r[1] for r in okr]) if okr else 0:11.1f} "
              f"{np.mean(m):8.1f}mm {np.max(m):6.1f}mm {np.mean([r[3] for r in rs]):6.1f} "
              f"{np.mean([r[4] for r in rs]):6.2f}")
    for seed, why in fails:
        print(f"  seed {seed}: {why}")
    c = build(CELL, a.seed)
    cam = c.devices.cameras["right"]
    cam.grab(colour=True)
    for label, kw in (("full frame, colour", {"colour": True}), ("40x40 window, colour",
                                                                 {"colour": True, "window": (236, 236, 40, 40)})):
        t0, s0 = time.process_time(), c.world.now
        for _ in range(100):
            cam.grab(**kw)
        print(f"{label:22s} {(time.process_time() - t0) * 10:6.2f} ms CPU a grab, "
              f"{100.0 / (c.world.now - s0):6.1f} grabs per sim second")


if __name__ == "__main__":
    main()
