"""Time of a vision-guided chair: the planner's chair acquired by ``reach`` (thesis §4.7; docs/architecture.md §6).

Plans ``plans/shapes/chair.shape`` with ``--acquire reach`` once, then runs it
in this process on each seed (as ``somass run PLAN --shape chair --seed K``
does) and prints, per seed and as medians: wall and CPU time of the run,
frames rendered, simulated seconds and whether it verified.  The goal is
≤ 5 s wall a chair on the project's 2-core machine.

The machine is shared, so CPU time (this process's, ``time.process_time``) is
the figure to compare; wall time is printed beside the load average it was
measured under.  ``--profile`` runs the seeds under cProfile and prints the
functions that took the most time.

    python tests/benchmarks/bench_vision_chair.py [--seeds 4,5,6] [--cell FILE] [--repeat N] [--profile]
"""
from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CHAIR = ROOT / "plans" / "shapes" / "chair.shape"


def plan_chair(directory: str) -> str:
    """The planner's reach chair, written into *directory*; returns its path."""
    out = os.path.join(directory, "reach-chair.txt")
    subprocess.run([sys.executable, "-c", "import sys; from somass.cli import main; sys.argv[0] = 'somass'; main()",
                    "plan", str(CHAIR), "--acquire", "reach", "-o", out], check=True, capture_output=True)
    return out


class FrameCount:
    """Counts the frames every renderer draws while it is installed (a wrapper round ``Renderer.render``)."""

    def __init__(self) -> None:
        from sim.render import Renderer

        self.frames = 0
        self._cls = Renderer
        self._render = Renderer.render

    def __enter__(self) -> "FrameCount":
        render = self._render

        def counted(renderer, *args, **kwargs):
            self.frames += 1
            return render(renderer, *args, **kwargs)

        self._cls.render = counted
        return self

    def __exit__(self, *exc) -> None:
        self._cls.render = self._render


def warm_up(plan: str, cell: str | None) -> None:
    """Imports, the plan parser and a first frame, so the first seed's time is its own."""
    from sim.cell import build
    from somass.run import prepare

    prepare(plan, cell=cell, shape=str(CHAIR), seed=0)
    build(cell, 0).rig.camera.grab()


def one_chair(plan: str, seed: int, cell: str | None) -> dict:
    """Run the plan on *seed*; its verdict, wall and CPU seconds, frames rendered and simulated seconds."""
    from somass.cli import open_session
    from somass.run import run_trial

    with FrameCount() as fc:
        w, c = time.perf_counter(), time.process_time()
        summary = run_trial(plan, open_session, cell=cell, shape=str(CHAIR), seed=seed)
        cpu, wall = time.process_time() - c, time.perf_counter() - w
    return {"seed": seed, "verified": bool(summary.get("verified")), "wall": wall, "cpu": cpu,
            "frames": fc.frames, "sim": float(summary.get("sim_time_s") or 0.0),
            "failed": "" if summary.get("verified") else str(summary.get("error") or summary.get("reasons"))[:70]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="4,5,6", help="comma-separated seeds (default 4,5,6)")
    ap.add_argument("--cell", default=None, help="a cell file (default: the default cell)")
    ap.add_argument("--repeat", type=int, default=1, help="runs per seed; the least CPU time is kept")
    ap.add_argument("--profile", action="store_true", help="print the top functions by own time")
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",") if s.strip()]
    with tempfile.TemporaryDirectory() as tmp:
        plan = plan_chair(tmp)
        warm_up(plan, a.cell)
        prof = cProfile.Profile() if a.profile else None
        rows = []
        for seed in seeds:
            best = None
            for _ in range(max(1, a.repeat)):
                if prof is not None:
                    prof.enable()
                r = one_chair(plan, seed, a.cell)
                if prof is not None:
                    prof.disable()
                if best is None or r["cpu"] < best["cpu"]:
                    best = r
            rows.append(best)
    load = os.getloadavg()
    print(f"vision-guided chair (plan --acquire reach), cell {a.cell or 'default'}; "
          f"load average {load[0]:.1f} {load[1]:.1f} {load[2]:.1f} on {os.cpu_count()} cores")
    print(f"{'seed':>5} {'verified':>8} {'wall s':>7} {'CPU s':>6} {'frames':>6} {'sim s':>7}  failure")
    for r in rows:
        print(f"{r['seed']:5d} {'yes' if r['verified'] else 'no':>8} {r['wall']:7.2f} {r['cpu']:6.2f} "
              f"{r['frames']:6d} {r['sim']:7.1f}  {r['failed']}")
    for label, group in (("all", rows), ("verified", [r for r in rows if r["verified"]])):
        if group:
            print(f"median ({label}, {len(group)}): {statistics.median(r['wall'] for r in group):.2f} s wall, "
                  f"{statistics.median(r['cpu'] for r in group):.2f} s CPU, "
                  f"{statistics.median(r['frames'] for r in group):.0f} frames a chair  (goal <= 5 s wall)")
    if prof is not None:
        s = io.StringIO()
        pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(25)
        print(s.getvalue())


if __name__ == "__main__":
    main()
