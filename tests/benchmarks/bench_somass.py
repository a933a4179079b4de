"""Seeded SOMASS assemblies (thesis §4.1.4: 517 real runs, 2.3 % failed).

Runs the planner's chair (plans/chair.txt) on N seeds of the default cell and
prints the verified count, simulated and wall time per assembly, and the peak
memory of the process (goals: >= 99 % verified, <= 1 s wall per assembly,
<= 300 MB).  ``--figures`` plans every figure under plans/shapes with
``somass plan`` and runs each on N seeds; ``--yaw`` widens the part
disturbance (the issue's ±30 mm / ±40°).

``--pat-experiment`` builds the chair and then tries a closing pat (Salmon
1989, §4.1.2) with the sweeping edge: the bottom layer pushed from +x and +y
to the unpadded figure's faces (+1 mm).  It prints the position errors
against the unpadded figure and the padded plan before and after, per part:
the trial that showed why a pat of the bottom layer alone cannot work
(docs/execution.md, "Patting"; the hand at 100 mm also lets the fingers push
the top levels).  ``zpat`` and ``somass plan --pat`` are measured by
``bench_pat.py``.

    python tests/benchmarks/bench_somass.py [--n 100] [--yaw 15] [--figures] [--plan FILE] [--pat-experiment]
"""
from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from sim.cell import build
from sim.score import Target, score
from somass.execution import execute, read_target_header, read_vplus, yaw_reading
from somass.lang.cellnames import default_cell_path, load_cell_names
from somass.lang.check import load_checked
from somass.lang.parser import split_lines
from somass.data import default_cell

ROOT = Path(__file__).resolve().parents[2]


def run_one(plan: Path, seed: int, disturbance) -> tuple[bool, float, float, str]:
    text = plan.read_text()
    prog = load_checked(plan, names=load_cell_names(default_cell_path()))
    header, _ = read_target_header(text)
    if yaw_reading("auto", header is not None) == "vplus":
        prog = read_vplus(prog)
    c = build(default_cell(), seed, disturbance=disturbance, cameras=False)
    ex = execute(prog, c.devices, split_lines(text))
    if ex.failure is not None:
        return False, ex.sim_time, ex.wall_time, str(ex.failure)
    if header is None:
        return True, ex.sim_time, ex.wall_time, ""
    s = score(c.world, Target.from_header(header, c.locations, c.spec.cube))
    return s.verified, ex.sim_time, ex.wall_time, "; ".join(s.reasons)


def _pat(ctx, origin, xmax: float, ymax: float, tol: float = 1.0) -> None:
    """The experimental pat: the edge pushes the bottom layer from +x to x = xmax + tol, then from +y."""
    from somass.geometry import Transform
    from somass.modules import sensorless as m

    arm, gripper, edge = m._devices(ctx, "pat", edge=True)
    gripper.open()
    gripper.wait()
    edge.lift()
    ox, oy, _ = origin.position
    for axis, face in ((0, xmax), (1, ymax)):
        stop = face + tol + edge.thickness / 2
        begin = stop + 25.0
        pts = [(ox + v, oy) if axis == 0 else (ox, oy + v) for v in (begin, stop)]
        yaw = 0.0 if axis == 0 else -90.0
        m._up(arm)
        m._go(arm, Transform.xyz_rz(*pts[0], m.SAFE_Z, yaw), m.TRANSIT_SPEED)
        m._go(arm, Transform.xyz_rz(*pts[0], 100.0, yaw), m.TRANSIT_SPEED)
        edge.lower()
        m._go(arm, Transform.xyz_rz(*pts[1], 100.0, yaw), m.SETTLE_SPEED)
        edge.lift()
        m._go(arm, Transform.xyz_rz(*pts[0], 100.0, yaw), m.TRANSIT_SPEED)
    m._up(arm)


def pat_experiment(plan: Path, n: int, disturbance) -> None:
    from somass.context import Context

    text = plan.read_text()
    prog = load_checked(plan, names=load_cell_names(default_cell_path()))
    header, _ = read_target_header(text)
    flat = {k: v for k, v in header.items() if k != "pads"}
    half = max(header["extent"][0], header["extent"][1]) * header["cube"] / 2.0
    sums = {"flat0": 0.0, "flat1": 0.0, "pad0": 0.0, "pad1": 0.0}
    per: dict[str, list[float]] = {}
    ok = 0
    for seed in range(n):
        c = build(default_cell(), seed, disturbance=disturbance, cameras=False)
        ex = execute(prog, c.devices, split_lines(text))
        if ex.failure is not None:
            print(f"  seed {seed}: {ex.failure}")
            continue
        tp = Target.from_header(header, c.locations, c.spec.cube)
        tf = Target.from_header(flat, c.locations, c.spec.cube)
        f0, p0 = score(c.world, tf), score(c.world, tp)
        _pat(Context(c.devices), c.locations[header.get("origin", "centre")], half, half)
        f1, p1 = score(c.world, tf), score(c.world, tp)
        ok += p1.verified
        for key, sc in (("flat0", f0), ("flat1", f1), ("pad0", p0), ("pad1", p1)):
            sums[key] += sum(q.position_error for q in sc.parts.values()) / len(sc.parts)
        for k in f0.parts:
            per.setdefault(k, [0.0, 0.0])
            per[k][0] += f0.parts[k].position_error
            per[k][1] += f1.parts[k].position_error
        topples = sum(e.kind == "topple" for e in c.world.events)
        if topples:
            print(f"  seed {seed}: {topples} topple(s) after the pat")
    print(f"pat experiment, {n} seeds: mean position error per part against the unpadded figure "
          f"{sums['flat0'] / n:.2f} mm before, {sums['flat1'] / n:.2f} mm after; against the padded plan "
          f"{sums['pad0'] / n:.2f} before, {sums['pad1'] / n:.2f} after; {ok}/{n} still verified")
    print("  per part, unpadded, before -> after (mm): " +
          " ".join(f"{k} {v[0] / n:.1f}->{v[1] / n:.1f}" for k, v in sorted(per.items())))


def bench(plan: Path, n: int, disturbance, label: str) -> tuple[int, int]:
    ok = 0
    sims, walls = [], []
    for seed in range(n):
        v, st, wt, why = run_one(plan, seed, disturbance)
        ok += v
        sims.append(st)
        walls.append(wt)
        if not v:
            print(f"  {label} seed {seed}: NOT verified: {why}")
    print(f"{label}: {ok}/{n} verified ({100.0 * ok / n:.1f} %), sim {sum(sims) / n:.1f} s and wall "
          f"{sum(walls) / n:.2f} s per assembly ({sum(sims) / sum(walls):.0f}x real time)")
    return ok, n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--xy", type=float, default=30.0, help="± mm part disturbance")
    ap.add_argument("--yaw", type=float, default=15.0, help="± degrees part disturbance")
    ap.add_argument("--figures", action="store_true", help="plan and run every figure under plans/shapes")
    ap.add_argument("--plan", type=Path, default=ROOT / "plans" / "chair.txt")
    ap.add_argument("--pat-experiment", action="store_true", help="try a trial bottom-layer pat after the plan")
    a = ap.parse_args()
    dist = (a.xy, a.yaw)
    print(f"disturbance ±{a.xy:g} mm, ±{a.yaw:g} deg; {a.n} seeds")
    if a.pat_experiment:
        pat_experiment(a.plan, a.n, dist)
    elif a.figures:
        tot = [0, 0]
        with tempfile.TemporaryDirectory() as d:
            for shape in sorted((ROOT / "plans" / "shapes").glob("*.shape")):
                out = Path(d) / f"{shape.stem}.txt"
                r = subprocess.run([sys.executable, "-m", "somass", "plan", str(shape), "-o", str(out)],
                                   capture_output=True, text=True)
                if r.returncode != 0:
                    print(f"{shape.stem}: the planner declined ({(r.stderr or r.stdout).strip().splitlines()[-1:]})")
                    continue
                k, n = bench(out, a.n, dist, shape.stem)
                tot[0] += k
                tot[1] += n
        print(f"all figures: {tot[0]}/{tot[1]} verified")
    else:
        bench(a.plan, a.n, dist, a.plan.stem)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"peak memory (max RSS of this process): {peak:.0f} MB (goal <= 300 MB for one run)")
    t0 = time.perf_counter()
    del t0


if __name__ == "__main__":
    main()
