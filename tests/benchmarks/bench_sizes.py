"""The largest files and functions of the software and the cell (the line counts the closing notes cite).

Usage::

    python tests/benchmarks/bench_sizes.py [ROOT]     # ROOT: a checkout or a `git archive` of one (default: here)

Counts are `wc -l` of every ``.py`` under ``somass/`` and ``sim/``, and a
function's length is ``end_lineno - lineno + 1`` from :mod:`ast`.
"""
from __future__ import annotations

import ast
import sys
from pathlib import Path

#: How many of the largest files and functions are printed.
TOP = 6


def main(root: Path) -> None:
    files = [p for d in ("somass", "sim") for p in (root / d).rglob("*.py")]
    sizes = sorted(((len(p.read_text().splitlines()), str(p.relative_to(root))) for p in files), reverse=True)
    funcs = []
    for p in files:
        for n in ast.walk(ast.parse(p.read_text())):
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)):
                funcs.append((n.end_lineno - n.lineno + 1, f"{p.relative_to(root)}:{n.name}"))
    funcs.sort(reverse=True)
    print("files:", ", ".join(f"{f} {n}" for n, f in sizes[:TOP]))
    print("functions:", ", ".join(f"{f} {n}" for n, f in funcs[:TOP]))
    print("total lines somass+sim:", sum(n for n, _ in sizes), "files:", len(files))


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("."))
