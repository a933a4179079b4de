"""A long fuzz campaign over every door a user's input comes through; prints the counts per outcome.

    python tests/benchmarks/fuzz.py --n 100000            # plans; shapes, headers and cells n/10 each
    python tests/benchmarks/fuzz.py --n 2000 --seed 7      # another stream

Each input comes from ``tests/fuzz_inputs.py`` with its own seed (seed base
+ index), so any bad input is replayed from the printed seed.  Plans go
through the checker and, when clean, through the interpreter under stub
modules (optionally read the V+ way); shapes through the shape loader;
target headers through the header reader and the scorer's
``Target.from_header``; cell files through the one cell loader.  Outcomes:
the door's own (``diagnostics``, ``clean-ran``, ``shape-error``, ...),
``unlocated`` (an error with no FILE:LINE:COL), and ``uncaught:<type>``.
Also printed: the slowest input per door and the largest Python heap peak
(tracemalloc, sampled on every ``--memory-every``-th input and on every
input over 64 KiB), against the goals of docs/limits.md (2 s, 300 MB under
1 MiB).  Not a test: it prints figures.
"""
from __future__ import annotations

import argparse
import collections
import random
import resource
import sys
import time
import tracemalloc
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import fuzz_inputs as F  # noqa: E402

#: Slower than this (s) or more heap than this (bytes) is counted as a breach of docs/limits.md's goals.
GOAL_SECONDS = 2.0
GOAL_BYTES = 300 << 20
#: Inputs at least this large are always measured for memory.
ALWAYS_MEASURE = 64 << 10

DOORS = {
    "plan": (F.random_plan, F.run_plan_stubbed),
    "shape": (F.random_shape, F.run_shape),
    "header": (F.random_header, F.run_header),
    "cell": (F.random_cell, F.run_cell),
}


def one(door: str, i: int, seed: int, memory_every: int, counts, worst, breaches) -> None:
    """Generate input *i* of *door* and feed it to the door, recording the outcome, time and heap."""
    gen, run = DOORS[door]
    s = seed * 1_000_003 + i
    x = gen(random.Random(f"{door}:{s}"))
    t0 = time.perf_counter()
    try:
        out = run(x)
    except Exception as exc:  # the point of the campaign: count what escapes, keep going
        out = f"uncaught:{type(exc).__name__}"
        print(f"{door} seed {s}: {type(exc).__name__}: {str(exc)[:200]}", file=sys.stderr)
    dt = time.perf_counter() - t0
    peak = 0
    if memory_every and (i % memory_every == 0 or len(x) >= ALWAYS_MEASURE):
        tracemalloc.start()   # a second run, traced: tracemalloc slows a run several times
        try:
            run(x)
        except Exception:  # already counted above
            pass
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    counts[door][out] += 1
    w = worst[door]
    if dt > w["seconds"]:
        w.update(seconds=dt, seconds_seed=s, seconds_size=len(x))
    if peak > w["bytes"]:
        w.update(bytes=peak, bytes_seed=s, bytes_size=len(x))
    if len(x) <= (1 << 20) and (dt > GOAL_SECONDS or peak > GOAL_BYTES):
        breaches.append((door, s, len(x), round(dt, 2), peak))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=10_000, help="plans (default 10,000)")
    ap.add_argument("--shapes", type=int, default=None, help="shapes (default n/10)")
    ap.add_argument("--headers", type=int, default=None, help="target headers (default n/10)")
    ap.add_argument("--cells", type=int, default=None, help="cell files (default n/10)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--memory-every", type=int, default=100, help="measure the heap every K-th input (0: never)")
    ap.add_argument("--progress", type=int, default=0, help="print progress every K inputs")
    ap.add_argument("--max-seconds", type=float, default=0, help="stop (and print the counts) after S seconds")
    a = ap.parse_args(argv)
    sizes = {"plan": a.n, "shape": a.shapes if a.shapes is not None else a.n // 10,
             "header": a.headers if a.headers is not None else a.n // 10,
             "cell": a.cells if a.cells is not None else a.n // 10}
    counts = {d: collections.Counter() for d in DOORS}
    worst = {d: {"seconds": 0.0, "bytes": 0} for d in DOORS}
    breaches: list = []
    for door in DOORS:   # warm up: build the parser, discover the modules, import the loaders
        DOORS[door][1](DOORS[door][0](random.Random(-1)))
    t0 = time.perf_counter()
    # The doors are interleaved in proportion to their sizes, so a campaign stopped early by
    # --max-seconds or Ctrl-C has covered every door; the counts are printed either way.
    total = max(sizes.values())
    done = {d: 0 for d in DOORS}
    try:
        for k in range(total):
            for door, n in sizes.items():
                while done[door] < n and done[door] * total <= k * n:
                    one(door, done[door], a.seed, a.memory_every, counts, worst, breaches)
                    done[door] += 1
            if a.progress and (k + 1) % a.progress == 0:
                print(f"  {k + 1}/{total}: " + ", ".join(f"{d} {v}" for d, v in done.items()), file=sys.stderr,
                      flush=True)
            if a.max_seconds and time.perf_counter() - t0 > a.max_seconds:
                print(f"stopped after --max-seconds {a.max_seconds:g}", file=sys.stderr)
                break
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
    sizes = done
    wall = time.perf_counter() - t0
    uncaught = 0
    print(f"fuzz campaign: seed {a.seed}, {sum(sizes.values())} inputs in {wall:.0f} s "
          f"(python tests/benchmarks/fuzz.py {' '.join(argv if argv is not None else sys.argv[1:])})")
    for door in DOORS:
        c = counts[door]
        if not sizes[door]:
            continue
        bad = sum(v for k, v in c.items() if k.startswith("uncaught") or k == "unlocated")
        uncaught += bad
        w = worst[door]
        print(f"{door:7} {sizes[door]:7d}: " + ", ".join(f"{k} {v}" for k, v in sorted(c.items())))
        print(f"{'':7}          slowest {w['seconds']:.3f} s (seed {w.get('seconds_seed')}, "
              f"{w.get('seconds_size')} bytes); largest heap peak {w['bytes'] / 2**20:.1f} MiB "
              f"(seed {w.get('bytes_seed')}, {w.get('bytes_size')} bytes)")
    print(f"uncaught or unlocated: {uncaught}; over {GOAL_SECONDS:g} s or {GOAL_BYTES >> 20} MiB: {len(breaches)}")
    for b in breaches[:20]:
        print(f"  breach: {b}")
    print(f"max RSS of the campaign process {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")
    return 1 if uncaught or breaches else 0


if __name__ == "__main__":
    raise SystemExit(main())
