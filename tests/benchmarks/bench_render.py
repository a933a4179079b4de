"""Frames per second of the renderer with the full sensor model (docs/architecture.md §6).

Renders the default cell's start scene (seven parts, the hand, the edge, the
regrasp table: what ``World.solids()`` gives) from the RTX camera's seeded
placement, grey and colour, at 512×512 and 640×480, and windows of interest.
Only the renderer is timed (no physics): the goal is ≥ 500 frames/s.

    python tests/benchmarks/bench_render.py [--frames N] [--seed S]
"""
from __future__ import annotations

import argparse
import time
from dataclasses import replace

from sim.camera import PinholeCamera
from sim.cell import build
from sim.render import Renderer
from sim.seeds import stream
from somass.data import default_cell


def rate(fn, n: int, repeats: int = 5) -> tuple[float, float]:
    """Frames/s over the best of *repeats* runs of n/repeats frames, by wall clock and by this process's CPU time.

    The machine is shared: the best run is the least disturbed one, and CPU
    time leaves out the time other processes held the cores.
    """
    fn()
    k = max(1, n // repeats)
    wall = cpu = float("inf")
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        for _ in range(k):
            fn()
        wall, cpu = min(wall, time.perf_counter() - t), min(cpu, time.process_time() - c)
    return k / wall, k / max(cpu, 1e-9)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    cell = build(default_cell(), a.seed)
    rig = cell.rig
    solids = cell.world.solids()
    lens = rig.camera.lens
    optics = rig.optics
    print(f"scene: {len(solids)} boxes; RTX camera {rig.placement.distance:.0f} mm from the hand, "
          f"pitch {rig.placement.pitch:.1f} deg, f {rig.placement.focal:.0f} px")
    for size in [(512, 512), (640, 480)]:
        cam = PinholeCamera(lens.pose, lens.focal * size[0] / lens.size[0], size)
        r = Renderer(size, optics.lamp, optics.camera.sensor, stream(a.seed, "bench"), a.seed)
        for colour in (False, True):
            wall, cpu = rate(lambda: r.render(cam, solids, colour=colour, dt=0.04), a.frames)
            print(f"{size[0]}x{size[1]} {'colour' if colour else 'grey  '}: {wall:7.0f} frames/s wall, "
                  f"{cpu:7.0f} by CPU time  (goal >= 500)")
        for win in [(200, 150, 200, 200), (240, 200, 40, 40)]:
            wall, cpu = rate(lambda: r.render(cam, solids, window=win, dt=0.01), a.frames)
            print(f"{size[0]}x{size[1]} window {win[2]}x{win[3]}: {wall:7.0f} frames/s wall, {cpu:7.0f} by CPU time")
    # through the device: the clock advances and the physics runs for each frame period
    wall, cpu = rate(lambda: rig.camera.grab(), a.frames // 4)
    print(f"rig.camera.grab() incl. 40 ms of world physics per frame: {wall:.0f} grabs/s wall, {cpu:.0f} by CPU time")


if __name__ == "__main__":
    main()
