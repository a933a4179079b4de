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

``--against REV`` measures a speed-up as a ratio under the same load: each
seed runs in two child processes, alternately, one on the tree as it is and
one with the simulator and vision files named by ``--files`` (default: all of
``sim/`` and ``somass/vision/`` that differ from REV) taken from git revision REV, everything else (the
modules other engineers change meanwhile) the same.  Each row says whether
the two runs ended in the same world to the bit (a digest of every part's
pose, the hand's pose, the clock and the frame count), which is what a
"same bits" optimisation must show; ``--pixels`` adds a CRC of every frame
rendered to it (so a changed picture that changed no decision shows too).

    python tests/benchmarks/bench_vision_chair.py [--seeds 4,5,6] [--cell FILE] [--repeat N] [--profile]
    python tests/benchmarks/bench_vision_chair.py --against REV [--files sim/pushers.py,sim/render.py@REV2,...] [--seeds ...] [--pixels]
"""
from __future__ import annotations

import argparse
import cProfile
import hashlib
import io
import json
import os
import pstats
import statistics
import subprocess
import sys
import tempfile
import time
import zlib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
CHAIR = ROOT / "plans" / "shapes" / "chair.shape"


def plan_chair(directory: str) -> str:
    """The planner's reach chair, written into *directory*; returns its path."""
    out = os.path.join(directory, "reach-chair.txt")
    subprocess.run([sys.executable, "-c", "import sys; from somass.cli import main; sys.argv[0] = 'somass'; main()",
                    "plan", str(CHAIR), "--acquire", "reach", "-o", out], check=True, capture_output=True)
    return out


class FrameCount:
    """Counts the frames every renderer draws while it is installed (a wrapper round ``Renderer.render``).

    With *pixels*, also a CRC of every frame's bytes in order (``crc``): two
    runs with the same CRC saw the same pictures, which is what a "same bits"
    change to the renderer or the vision must show (the end-of-run digest
    alone would miss a changed frame that changed no decision).
    """

    def __init__(self, pixels: bool = False) -> None:
        from sim.render import Renderer

        self.frames = 0
        self.crc = 0
        self._pixels = pixels
        self._cls = Renderer
        self._render = Renderer.render

    def __enter__(self) -> "FrameCount":
        render = self._render

        def counted(renderer, *args, **kwargs):
            self.frames += 1
            img = render(renderer, *args, **kwargs)
            if self._pixels:
                self.crc = zlib.crc32(repr(img.shape).encode(), self.crc)
                self.crc = zlib.crc32(np.ascontiguousarray(img).data, self.crc)
            return img

        self._cls.render = counted
        return self

    def __exit__(self, *exc) -> None:
        self._cls.render = self._render


def warm_up(plan: str, cell: str | None) -> None:
    """Imports, the plan parser and a first frame, so the first seed's time is its own."""
    from sim.cell import build
    from somass.run import prepare

    prepared = prepare(plan, cell=cell, shape=str(CHAIR), seed=0)
    build(str(prepared.cell_path), 0).rig.camera.grab()


def digest(world, frames: int, crc: int | None = None) -> str:
    """The end of a run to the bit: every part's pose, the hand's pose, the clock and the frames drawn (and their CRC)."""
    h = hashlib.sha256()
    for name in sorted(world.parts):
        h.update(name.encode())
        h.update(world.part_pose(name).matrix.tobytes())
    h.update(world.hand_pose.matrix.tobytes())
    h.update(repr((world.now, frames, len(world.events))).encode())
    if crc is not None:
        h.update(repr(crc).encode())
    return h.hexdigest()[:16]


def one_chair(plan: str, seed: int, cell: str | None, pixels: bool = False) -> dict:
    """Run the plan on *seed*; its verdict, wall and CPU seconds, frames rendered, simulated seconds and digest."""
    from somass.cli import open_session
    from somass.run import run_trial

    opened = []

    def recording_open(*args, **kwargs):
        session = open_session(*args, **kwargs)
        opened.append(session)
        return session

    with FrameCount(pixels) as fc:
        w, c = time.perf_counter(), time.process_time()
        summary = run_trial(plan, recording_open, cell=cell, shape=str(CHAIR), seed=seed)
        cpu, wall = time.process_time() - c, time.perf_counter() - w
    return {"seed": seed, "verified": bool(summary.get("verified")), "wall": wall, "cpu": cpu,
            "frames": fc.frames, "sim": float(summary.get("sim_time_s") or 0.0),
            "digest": digest(opened[-1].cell.world, fc.frames, fc.crc if pixels else None) if opened else "",
            "failed": "" if summary.get("verified") else str(summary.get("error") or summary.get("reasons"))[:70]}


def reference_tree(rev: str, files: list[str] | None, directory: str) -> list[str]:
    """A copy of ``sim/`` (and ``somass/``) in *directory* with *files* as they were at *rev*.

    The default *files* are those of ``sim/`` and ``somass/vision/`` that
    differ from *rev*.  ``somass/`` is copied whole from the tree (the modules
    other engineers change meanwhile stay the same in both runs) and put
    first on the reference child's path, over the editable install.
    """
    import shutil

    ignore = shutil.ignore_patterns("__pycache__")
    shutil.copytree(ROOT / "sim", os.path.join(directory, "sim"), ignore=ignore)
    shutil.copytree(ROOT / "somass", os.path.join(directory, "somass"), ignore=ignore)
    if files is None:
        out = subprocess.run(["git", "diff", "--name-only", rev, "--", "sim", "somass/vision"], cwd=ROOT, check=True,
                             capture_output=True, text=True).stdout
        files = [f for f in out.split() if f.endswith(".py")]
    for spec in files:
        f, _, at = spec.partition("@")          # FILE@REV: this file from another revision
        old = subprocess.run(["git", "show", f"{at or rev}:{f}"], cwd=ROOT, capture_output=True)
        target = os.path.join(directory, f)
        if old.returncode != 0:          # new since rev: the reference has no such file
            if os.path.exists(target):
                os.remove(target)
            continue
        with open(target, "wb") as fh:
            fh.write(old.stdout)
    return files


def child(plan: str, seeds: list[int], cell: str | None, repeat: int, pixels: bool) -> None:
    """Child mode of --against: warm up, run the seeds, print one JSON line per seed."""
    import sim
    import somass

    warm_up(plan, cell)
    for seed in seeds:
        best = None
        for _ in range(max(1, repeat)):
            r = one_chair(plan, seed, cell, pixels)
            if best is None or r["cpu"] < best["cpu"]:
                best = r
        best["sim_package"] = os.path.dirname(sim.__file__)
        best["somass_package"] = os.path.dirname(somass.__file__)
        print(json.dumps(best), flush=True)


def against(rev: str, files: list[str] | None, plan: str, seeds: list[int], cell: str | None, repeat: int,
            tmp: str, pixels: bool = False, frozen: bool = False) -> None:
    """Each seed in two child processes, alternately on the reference tree and on this one; the ratios.

    With *frozen* the new side runs on a copy of ``sim/`` and ``somass/`` taken
    now, so that others' commits during a long measurement reach neither side.
    """
    import shutil

    ref_dir = os.path.join(tmp, "reference")
    os.makedirs(ref_dir)
    taken = reference_tree(rev, files, ref_dir)
    new_dir = str(ROOT)
    if frozen:
        new_dir = os.path.join(tmp, "new")
        for package in ("sim", "somass"):
            shutil.copytree(ROOT / package, os.path.join(new_dir, package), ignore=shutil.ignore_patterns("__pycache__"))
    print(f"reference: sim/ and somass/ with {', '.join(taken) or 'nothing'} as at {rev}")
    base = [sys.executable, __file__, "--child", "--plan", plan, "--repeat", str(repeat)] + \
        (["--cell", cell] if cell else []) + (["--pixels"] if pixels else [])

    def run(which: str, seed: int) -> dict:
        env = dict(os.environ)
        if which == "reference":
            env["PYTHONPATH"] = ref_dir + os.pathsep + env.get("PYTHONPATH", "")
        elif frozen:
            env["PYTHONPATH"] = new_dir + os.pathsep + env.get("PYTHONPATH", "")
        out = subprocess.run(base + ["--seeds", str(seed)], env=env, check=True, capture_output=True, text=True)
        row = json.loads(out.stdout.strip().splitlines()[-1])
        want = ref_dir if which == "reference" else new_dir
        for package in ("sim", "somass"):
            if not row[f"{package}_package"].startswith(want):
                raise SystemExit(f"the {which} child imported {package} from {row[package + '_package']}, not {want}")
        return row

    print(f"{'seed':>5} {'ref CPU':>7} {'new CPU':>7} {'ratio':>6} {'ref wall':>8} {'new wall':>8} {'frames':>6} "
          f"{'verified ref/new':>16}  same bits")
    ratios, walls, same = [], [], []
    got_r, got_n, cpu_r, cpu_n, wall_r, wall_n = [], [], [], [], [], []
    for k, seed in enumerate(seeds):
        order = ("reference", "new") if k % 2 == 0 else ("new", "reference")
        got = {which: run(which, seed) for which in order}
        r, n = got["reference"], got["new"]
        ratios.append(n["cpu"] / r["cpu"])
        walls.append(n["wall"] / r["wall"])
        same.append(r["digest"] == n["digest"])
        got_r.append(r["verified"])
        got_n.append(n["verified"])
        cpu_r.append(r["cpu"])
        cpu_n.append(n["cpu"])
        wall_r.append(r["wall"])
        wall_n.append(n["wall"])
        print(f"{seed:5d} {r['cpu']:7.2f} {n['cpu']:7.2f} {ratios[-1]:6.3f} {r['wall']:8.2f} {n['wall']:8.2f} "
              f"{n['frames']:6d} {('yes' if r['verified'] else 'no') + '/' + ('yes' if n['verified'] else 'no'):>16}  "
              f"{'yes' if same[-1] else 'NO (' + r['digest'] + ' vs ' + n['digest'] + ')'}")
    load = os.getloadavg()
    print(f"verified: reference {sum(got_r)}/{len(seeds)}, new {sum(got_n)}/{len(seeds)}; "
          f"median CPU s a chair: reference {statistics.median(cpu_r):.2f}, new {statistics.median(cpu_n):.2f}; "
          f"median wall s: reference {statistics.median(wall_r):.2f}, new {statistics.median(wall_n):.2f}")
    print(f"new/reference CPU: median {statistics.median(ratios):.3f} (min {min(ratios):.3f}, max {max(ratios):.3f}); "
          f"wall: median {statistics.median(walls):.3f}; same bits on {sum(same)}/{len(same)} seeds; "
          f"load average {load[0]:.1f} on {os.cpu_count()} cores")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="4,5,6", help="comma-separated seeds (default 4,5,6)")
    ap.add_argument("--cell", default=None, help="a cell file (default: the default cell)")
    ap.add_argument("--repeat", type=int, default=1, help="runs per seed; the least CPU time is kept")
    ap.add_argument("--profile", action="store_true", help="print the top functions by own and by cumulative time (BENCH_PROFILE_OUT=FILE: also dump the stats)")
    ap.add_argument("--against", metavar="REV", help="ratio against sim/ files as at git revision REV")
    ap.add_argument("--files", help="with --against: comma-separated sim/ files to take from REV (FILE@REV2: from REV2)")
    ap.add_argument("--pixels", action="store_true",
                    help="the digest includes a CRC of every frame rendered (slower; for same-bits checks)")
    ap.add_argument("--frozen", action="store_true",
                    help="with --against: the new side runs on a copy of sim/ and somass/ taken at the start")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--plan", help=argparse.SUPPRESS)
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",") if s.strip()]
    if a.child:
        child(a.plan, seeds, a.cell, a.repeat, a.pixels)
        return
    with tempfile.TemporaryDirectory() as tmp:
        plan = plan_chair(tmp)
        if a.against:
            files = [f.strip() for f in a.files.split(",") if f.strip()] if a.files else None
            against(a.against, files, plan, seeds, a.cell, a.repeat, tmp, a.pixels, a.frozen)
            return
        warm_up(plan, a.cell)
        prof = cProfile.Profile() if a.profile else None
        rows = []
        for seed in seeds:
            best = None
            for _ in range(max(1, a.repeat)):
                if prof is not None:
                    prof.enable()
                r = one_chair(plan, seed, a.cell, a.pixels)
                if prof is not None:
                    prof.disable()
                if best is None or r["cpu"] < best["cpu"]:
                    best = r
            rows.append(best)
    load = os.getloadavg()
    print(f"vision-guided chair (plan --acquire reach), cell {a.cell or 'default'}; "
          f"load average {load[0]:.1f} {load[1]:.1f} {load[2]:.1f} on {os.cpu_count()} cores")
    print(f"{'seed':>5} {'verified':>8} {'wall s':>7} {'CPU s':>6} {'frames':>6} {'sim s':>7} {'digest':>16}  failure")
    for r in rows:
        print(f"{r['seed']:5d} {'yes' if r['verified'] else 'no':>8} {r['wall']:7.2f} {r['cpu']:6.2f} "
              f"{r['frames']:6d} {r['sim']:7.1f} {r['digest']:>16}  {r['failed']}")
    for label, group in (("all", rows), ("verified", [r for r in rows if r["verified"]])):
        if group:
            print(f"median ({label}, {len(group)}): {statistics.median(r['wall'] for r in group):.2f} s wall, "
                  f"{statistics.median(r['cpu'] for r in group):.2f} s CPU, "
                  f"{statistics.median(r['frames'] for r in group):.0f} frames a chair  (goal <= 5 s wall)")
    if prof is not None:
        for key in ("tottime", "cumulative"):
            s = io.StringIO()
            pstats.Stats(prof, stream=s).sort_stats(key).print_stats(30)
            print(s.getvalue())
        if os.environ.get("BENCH_PROFILE_OUT"):
            prof.dump_stats(os.environ["BENCH_PROFILE_OUT"])


if __name__ == "__main__":
    main()
