"""Benchmark: the exact-cover solver on the Soma cube (thesis §4.1.2 stage 1).

Prints, best of several repeats, in-process:
  * all 240 unique cube solutions (symmetry-broken search; goal <= 25 ms),
  * all 11,520 labelled solutions, by expanding the unique ones' orbits
    (goal <= 0.5 s) and by the plain search with no symmetry used,
  * the one-off precomputation (placements, symmetry group, tables).

Run:  python tests/benchmarks/bench_solve.py [--repeat N]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from somass.planner.shape import load_shape
from somass.planner.solver import Cover

ROOT = Path(__file__).resolve().parents[2]


def best(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    shape = load_shape(ROOT / "plans" / "shapes" / "cube.shape")

    def prep():
        c = Cover(shape)
        c.placements, c._by_low, c.symmetries, c._breaker, c._perm_tables
        return c

    t_prep, cover = best(prep, args.repeat)
    t_u, uniq = best(cover.unique, args.repeat)
    t_l, lab = best(cover.all_labelled_from_unique, args.repeat)
    t_p, plain = best(cover.labelled, max(1, args.repeat // 3))
    assert len(uniq) == 240 and len(lab) == 11520 == len(plain)
    print(f"cube: precomputation (placements, group of {len(cover.symmetries)}, tables)  {t_prep * 1e3:7.1f} ms")
    print(f"cube: all {len(uniq)} unique solutions (symmetry-broken)              {t_u * 1e3:7.1f} ms   goal <= 25 ms")
    print(f"cube: all {len(lab)} labelled solutions (orbits of the unique)       {t_l * 1e3:7.1f} ms   goal <= 500 ms")
    print(f"cube: all {len(plain)} labelled solutions (plain search, no symmetry) {t_p * 1e3:7.1f} ms")
    print(f"cube: unique + labelled from scratch (prep + unique + orbits)        {(t_prep + t_u + t_l) * 1e3:7.1f} ms")


if __name__ == "__main__":
    main()
