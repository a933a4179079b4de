"""``somass check`` time against input size, for the input shapes that once cost quadratic time or memory.

    python tests/benchmarks/bench_check_scaling.py [--max-kib 1024] [--repeat 3]

For each shape, plans of 1 KiB, 4 KiB, ... up to ``--max-kib`` are checked
(``check_bytes``: decode, parse, check, with the default cell and modules);
printed are the wall and CPU seconds (best of ``--repeat``), the CPU
microseconds per byte, the Python heap peak
(tracemalloc, a separate run) and, per shape, the ratio of the largest
input's CPU time per byte to the smallest's.  Goal (docs/limits.md): the ratio
is at most 3, that is, cost linear in the input.

Shapes (each once quadratic, or a baseline):

* ``args-line``: one ``CALL zget(b4.get,1,1,...)`` line (20,000 arguments took 32 s);
* ``undefined``: lines ``y = aN`` of undefined names (4,000 took 33 s: the did-you-mean);
* ``sum-line``: one line ``x = 1+1+1...`` (1 MB took 13.5 s and 1.19 GB);
* ``defined-then-undefined``: N names assigned, then N misspelt (the did-you-mean's index);
* ``plan56``: the thesis's plan repeated (clean, the common case);
* ``long-lines``: clean lines of 30 to 90 tokens (each shape parsed by lark once, then cached);
* ``distinct``: lines of many different expression shapes (each one new to the skeleton cache).
"""
from __future__ import annotations

import argparse
import time
import tracemalloc
from pathlib import Path

from somass.lang.cellnames import default_cell_path, load_cell_names
from somass.lang.check import check_bytes
from somass.registry import default_registry

ROOT = Path(__file__).resolve().parents[2]


def _fill(unit, size: int) -> bytes:
    """Whole lines from *unit(i)*, as many as fit in *size* bytes."""
    out, n, i = [], 0, 0
    while True:
        line = unit(i)
        if n + len(line) > size:
            return "".join(out).encode()
        out.append(line)
        n += len(line)
        i += 1


def shapes(size: int) -> dict[str, bytes]:
    plan56 = [ln for ln in (ROOT / "plans" / "plan56.txt").read_text().splitlines(keepends=True)
              if ln.strip() and not ln.lstrip().upper().startswith((".PROGRAM", ".END", ";"))]
    # (statements only: repeats stay clean, and 1 KiB is not all comments)
    return {
        "args-line": ("CALL zget(b4.get" + ",1" * max(1, (size - 18) // 2) + ")\n").encode(),
        "undefined": _fill(lambda i: f"y=a{i}\n", size),
        "sum-line": ("x = 1" + "+1" * max(1, (size - 6) // 2) + "\n").encode(),
        "defined-then-undefined": _fill(lambda i: f"v{i // 2} = 1\n" if i % 2 == 0 else f"y = v{i // 2}x\n", size),
        "plan56": _fill(lambda i: plan56[i % len(plan56)], size),
        "long-lines": _fill(lambda i: "CALL zmanip(table, RZ(-180):RY(-90),1,0,2,RZ(0),0,0,2)\n" if i % 2 else
                            "x = " + "+".join(["(1*2)"] * 30) + "\n", size),
        "distinct": _fill(lambda i: f"x{i % 97} = " + "+".join(["(1*2)"] * (1 + i % 13)) + "-" * (i % 5) + "3\n",
                          size),
    }


def timed(data: bytes, registry, names, repeat: int) -> tuple[float, float]:
    """Best wall and best CPU seconds of *repeat* checks (CPU time is steadier on a shared machine)."""
    wall = cpu = float("inf")
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        check_bytes(data, "bench.txt", registry, names)
        wall, cpu = min(wall, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
    return wall, cpu


def heap(data: bytes, registry, names) -> int:
    tracemalloc.start()
    check_bytes(data, "bench.txt", registry, names)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--max-kib", type=int, default=1024)
    ap.add_argument("--repeat", type=int, default=3, help="best of R runs (inputs of 256 KiB and more: 1)")
    a = ap.parse_args(argv)
    registry, names = default_registry(), load_cell_names(default_cell_path())
    check_bytes(b"CALL sinit()\n", "warm.txt", registry, names)
    sizes = []
    k = 1
    while k <= a.max_kib:
        sizes.append(k << 10)
        k *= 4
    if sizes[-1] != a.max_kib << 10:
        sizes.append(a.max_kib << 10)
    print(f"{'shape':24} {'bytes':>8} {'wall s':>8} {'CPU s':>8} {'CPU us/B':>8} {'heap MiB':>8}  problems")
    worst_ratio = 0.0
    for name in shapes(1):
        per_byte = []
        for size in sizes:
            data = shapes(size)[name]
            wall, t = timed(data, registry, names, a.repeat if size < (256 << 10) else 1)
            peak = heap(data, registry, names)
            n = len(check_bytes(data, "bench.txt", registry, names))
            per_byte.append(t / len(data))
            print(f"{name:24} {len(data):8d} {wall:8.3f} {t:8.3f} {1e6 * t / len(data):8.3f} {peak / 2**20:8.1f}  {n}")
        ratio = per_byte[-1] / per_byte[0]
        worst_ratio = max(worst_ratio, ratio)
        print(f"{name:24} ratio of CPU time per byte, {sizes[-1] >> 10} KiB / {sizes[0] >> 10} KiB: {ratio:.2f}")
    print(f"worst ratio {worst_ratio:.2f} (goal <= 3)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
