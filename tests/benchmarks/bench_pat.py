"""Patting the finished figure (thesis §4.1.2; Salmon 1989): how close zpat brings the parts to the unpadded figure.

For each figure, ``somass plan --pat`` is run once and the plan executed on
seeds START … START+N-1 of the default cell.  Printed per figure: how many
verified against the *unpadded* figure (the patted plan's header has no pads),
the mean distance of a part from its unpadded place (each part's worst cube,
``sim.score``'s position error) after patting, and before it (the same run
scored at the last ``zput``, from the plan's pads-free target), topples, and
simulated and wall time per assembly.  Goals (docs/execution.md, "Patting"):
chair ≤ 1 mm mean, every figure ≥ 99 % verified.  Diagnose on seeds 0–999,
report on 1000–1199.

    python tests/benchmarks/bench_pat.py [--figures chair,cube] [--n 20] [--start 1000] [--yaw 15]
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from sim.cell import build
from sim.score import Target, score
from somass.execution import execute, read_target_header
from somass.lang.cellnames import default_cell_path, load_cell_names
from somass.lang.check import load_checked
from somass.lang.parser import split_lines
from somass.data import default_cell

ROOT = Path(__file__).resolve().parents[2]


def _mean_error(sc) -> float:
    return sum(p.position_error for p in sc.parts.values()) / len(sc.parts)


def run(plan: Path, seeds, disturbance) -> dict:
    text = plan.read_text()
    prog = load_checked(plan, names=load_cell_names(default_cell_path()))
    header, _ = read_target_header(text)
    lines = split_lines(text)
    last_put = max(i for i, ln in enumerate(text.splitlines(), 1) if ln.strip().upper().startswith("CALL ZPUT("))
    out = {"n": 0, "ok": 0, "before": 0.0, "after": 0.0, "topples": 0, "sim": 0.0, "wall": 0.0, "fails": []}
    for seed in seeds:
        c = build(default_cell(), seed, disturbance=disturbance, cameras=False)
        target = Target.from_header(header, c.locations, c.spec.cube)
        snap: dict = {}

        def on_line(rec, c=c, target=target, snap=snap):
            # the first zpat line starts: score the unpatted figure once
            if "before" not in snap and getattr(rec, "line", 0) > last_put:
                snap["before"] = _mean_error(score(c.world, target))
        t0 = time.perf_counter()
        ex = execute(prog, c.devices, lines, on_line=on_line)
        out["wall"] += time.perf_counter() - t0
        out["sim"] += ex.sim_time
        out["n"] += 1
        s = score(c.world, target)
        out["topples"] += sum(e.kind == "topple" for e in c.world.events)
        if ex.failure is not None or not s.verified:
            out["fails"].append((seed, str(ex.failure) if ex.failure else "; ".join(s.reasons)))
        out["ok"] += ex.failure is None and s.verified
        out["after"] += _mean_error(s)
        out["before"] += snap.get("before", _mean_error(s))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--figures", default="chair", help="comma-separated figure names, or 'all'")
    ap.add_argument("--n", type=int, default=20)
    ap.add_argument("--start", type=int, default=1000)
    ap.add_argument("--xy", type=float, default=30.0)
    ap.add_argument("--yaw", type=float, default=15.0)
    a = ap.parse_args()
    shapes = sorted((ROOT / "plans" / "shapes").glob("*.shape"))
    if a.figures != "all":
        want = a.figures.split(",")
        shapes = [s for s in shapes if s.stem in want]
    seeds = range(a.start, a.start + a.n)
    print(f"disturbance ±{a.xy:g} mm, ±{a.yaw:g} deg; seeds {a.start}..{a.start + a.n - 1}")
    tot = [0, 0]
    with tempfile.TemporaryDirectory() as d:
        for shape in shapes:
            plan = Path(d) / f"{shape.stem}.txt"
            r = subprocess.run([sys.executable, "-m", "somass", "plan", str(shape), "--pat", "-o", str(plan)],
                               capture_output=True, text=True)
            if r.returncode != 0:
                print(f"{shape.stem}: the planner declined: {(r.stderr or r.stdout).strip()[-200:]}")
                continue
            o = run(plan, seeds, (a.xy, a.yaw))
            n = o["n"]
            tot[0] += o["ok"]
            tot[1] += n
            print(f"{shape.stem}: {o['ok']}/{n} verified unpadded; mean part error {o['before'] / n:.2f} mm at the "
                  f"last zput -> {o['after'] / n:.2f} mm patted; {o['topples']} topple(s); sim {o['sim'] / n:.1f} s, "
                  f"wall {o['wall'] / n:.2f} s per assembly", flush=True)
            for seed, why in o["fails"][:5]:
                print(f"    seed {seed}: {why}")
    print(f"all: {tot[0]}/{tot[1]} verified against the unpadded figures")


if __name__ == "__main__":
    main()
