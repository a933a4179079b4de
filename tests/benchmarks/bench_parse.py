"""Benchmark: parse and check a generated 10,000-line plan (goal under 1 s).

Run:  python tests/benchmarks/bench_parse.py [LINES]

The plan repeats plan56's kinds of lines (zpcalc, zpatget, zget, zmanip,
zput with ':' compositions and comments), so it exercises the same grammar
paths as the planner's output.  Prints the wall time of each stage (best of 3).
"""
from __future__ import annotations

import sys
import time

from somass.lang.cellnames import default_cell_path, load_cell_names
from somass.lang.check import check_program
from somass.lang.parser import parse, split_lines
from somass.registry import default_registry

BLOCK = [
    ";----- The placing of part {i} -----",
    "CALL zpcalc(centre, p{i}.put, 1,-1.2,2*gap, 0*gap, drop)",
    "CALL zpatget(b4.get, RZ(90), -1.5,0.5, RZ(0), -1.5,0.5)",
    "CALL zget(b4.get:RZ(0))",
    "; - Straight case.",
    "CALL zmanip(table, RZ(-180):RY(-90),1,0,2,RZ(0),0,0,2)",
    "q{i} = SHIFT(p{i}.put, 0, 0, 2*cube):RZ(-90):RZ(0)",
    "CALL zput(q{i})",
    "",
    ";",
]


def generate(n_lines: int) -> str:
    out: list[str] = ["CALL sinit()"]
    i = 0
    while len(out) < n_lines - 1:
        out += [line.format(i=i) for line in BLOCK]
        i += 1
    out = out[: n_lines - 1] + [".END"]
    return "\n".join(out) + "\n"


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 10_000
    text = generate(n)
    registry = default_registry()
    names = load_cell_names(default_cell_path())
    parse("CALL sinit()\n")  # build the parser once (grammar load is not what we measure)
    best = {"parse": 1e9, "check": 1e9, "total": 1e9}
    for _ in range(3):
        t0 = time.perf_counter()
        prog = parse(text, "bench.txt")
        t1 = time.perf_counter()
        diags = check_program(prog, split_lines(text), registry, names)
        t2 = time.perf_counter()
        assert diags == [], diags[:3]
        best = {"parse": min(best["parse"], t1 - t0), "check": min(best["check"], t2 - t1),
                "total": min(best["total"], t2 - t0)}
    print(f"lines: {n}  statements: {len(prog.body)}")
    print(f"parse: {best['parse']:.3f} s  check: {best['check']:.3f} s  parse+check: {best['total']:.3f} s "
          f"(goal < 1 s: {'met' if best['total'] < 1 else 'NOT met'})")
    # the slow path: one syntax error forces the line-by-line re-parse
    bad = text.replace("CALL zget(b4.get:RZ(0))", "CALL zget(b4.get:RZ(0)", 1)
    t0 = time.perf_counter()
    try:
        parse(bad, "bench.txt")
    except Exception as e:  # PlanError
        n_err = len(getattr(e, "diagnostics", ()))
    t1 = time.perf_counter()
    print(f"with one syntax error (line-by-line re-parse): {t1 - t0:.3f} s, {n_err} error(s) reported")


if __name__ == "__main__":
    main()
