"""The thesis's §8.7 timing table, redone: our visual routines beside the thesis's and an OpenCV-only pipeline.

Run:  python tests/benchmarks/bench_vision.py [--repeat N]

The scene is figure 8-2's: one Soma part on the clear black cloth (drawn by
``somass.vision.synth``, wood grain and sensor noise included), at 256×256 and
128×128, and a 40×40 window on a corner of the part (the window of the gap
tracking, §8.7).  Each stage is timed as the best of many interleaved
batches, ours and OpenCV's alternating, so background load hits both alike.

Ours is the thesis's pipeline (``somass.vision.pipeline.analyse``):
subsampled histogram (step 2), 8 passes of ¼[1,2,1] and the valley search,
binarise, the raster scan with the width check, the observer tracer, the
corner worm (w=10, a=7) with its edge list, and the §8.4 attributes.

OpenCV's does the same job with OpenCV's primitives: ``calcHist`` on the
subsampled frame, ``threshold(OTSU)``, ``findContours(RETR_EXTERNAL,
CHAIN_APPROX_NONE)``, and per contour ``moments``, ``contourArea``,
``arcLength`` and ``approxPolyDP`` (for the corners).
"""
from __future__ import annotations

import argparse
import math
import sys
import time

import cv2
import numpy as np

from somass.vision import synth
from somass.vision.corners import corner, edges
from somass.vision.histogram import histogram
from somass.vision.attributes import attributes
from somass.vision.pipeline import analyse
from somass.vision.threshold import valley
from somass.vision.trace import binarise, find_boundaries

THESIS = {  # §8.7, ms: 256×256, 128×128
    "acquire image": (20, 20), "transfer data": (200, 50), "compute histogram": (120, 60),
    "smooth and threshold": (200, 200), "trace": (40, 40), "corner": (40, 40), "total": (620, 410),
}


def frames(seed: int = 8):
    rng = np.random.default_rng(seed)
    look = synth.Look(grain=20, noise=3)
    f256 = synth.draw(rng, [synth.ell(128, 128, 30, 20)], (256, 256), look)
    f128 = synth.draw(rng, [synth.ell(64, 64, 15, 20)], (128, 128), look)
    corner_xy = synth.ell(128, 128, 30, 20)[0]
    win = (int(corner_xy[0]) - 20, int(corner_xy[1]) - 20, 40, 40)
    return f256, f128, win


def best(fn, batches: int, per: int) -> float:
    """Best time per call (µs) over *batches* batches of *per* calls."""
    t_best = math.inf
    for _ in range(batches):
        t = time.perf_counter()
        for _ in range(per):
            fn()
        t_best = min(t_best, (time.perf_counter() - t) / per)
    return t_best * 1e6


def cpu(fn, calls: int) -> float:
    """CPU time per call (µs) by ``time.process_time`` over *calls* calls: not charged for time the
    process waits while other jobs run, so steadier than wall time on a loaded machine."""
    t = time.process_time()
    for _ in range(calls):
        fn()
    return (time.process_time() - t) / calls * 1e6


def ours_stages(img, window):
    h = histogram(img, step=2, window=window)
    T = valley(h).threshold
    b = binarise(img, T, window)
    bs = find_boundaries(b, k=3)
    return {
        "compute histogram": lambda: histogram(img, step=2, window=window),
        "smooth and threshold": lambda: valley(h).threshold,
        "trace": lambda: find_boundaries(binarise(img, T, window), k=3),
        "corner": lambda: [edges(x, corner(x)) for x in bs],
        "attributes": lambda: [attributes(x) for x in bs],
        "total": lambda: _touch(analyse(img, window=window)),
    }


def _touch(scene):
    for o in scene.objects:
        o.attributes, o.edges
    return scene


def opencv_stages(img, window):
    view = img if window is None else img[window[1]:window[1] + window[3], window[0]:window[0] + window[2]]
    view = np.ascontiguousarray(view)
    sub = np.ascontiguousarray(view[::2, ::2])
    _, bw = cv2.threshold(view, 0, 1, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    cs, _ = cv2.findContours(bw, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)

    def per_contour(cs):
        out = []
        for c in cs:
            if len(c) < 8:
                continue
            out.append((cv2.moments(c), cv2.contourArea(c), cv2.arcLength(c, True), cv2.approxPolyDP(c, 3.0, True)))
        return out

    def total():
        cv2.calcHist([sub], [0], None, [256], [0, 256])
        _, b = cv2.threshold(view, 0, 1, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
        c, _ = cv2.findContours(b, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        return per_contour(c)

    return {
        "compute histogram": lambda: cv2.calcHist([np.ascontiguousarray(view[::2, ::2])], [0], None, [256], [0, 256]),
        "smooth and threshold": lambda: cv2.threshold(view, 0, 1, cv2.THRESH_BINARY + cv2.THRESH_OTSU),
        "trace": lambda: cv2.findContours(bw, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE),
        "corner": lambda: [cv2.approxPolyDP(c, 3.0, True) for c in cs if len(c) >= 8],
        "attributes": lambda: [(cv2.moments(c), cv2.contourArea(c), cv2.arcLength(c, True)) for c in cs if len(c) >= 8],
        "total": total,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=40, help="interleaved batches per stage (default 40)")
    ap.add_argument("--per", type=int, default=50, help="calls per batch (default 50)")
    args = ap.parse_args(argv)
    f256, f128, win = frames()
    cases = [("256×256", f256, None), ("128×128", f128, None), ("40×40 window", f256, win)]
    rows = ["compute histogram", "smooth and threshold", "trace", "corner", "attributes", "total"]
    res = {}
    for name, img, w in cases:
        o, c = ours_stages(img, w), opencv_stages(img, w)
        for r in rows:
            to, tc = math.inf, math.inf
            for _ in range(args.repeat):
                to = min(to, best(o[r], 1, args.per))
                tc = min(tc, best(c[r], 1, args.per))
            res[name, r] = (to, tc)
        sc = analyse(img, window=w)
        res[name, "objects"] = (len(sc.objects), sum(len(x.corner_index) for x in sc.objects))

    print("Visual routines, §8.7 redone (times per frame; ours and OpenCV in µs, the thesis in ms)")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, opencv {cv2.__version__}, "
          f"best of {args.repeat} interleaved batches of {args.per}")
    print()
    hdr = (f"{'process':22s} | {'thesis 256²':>11s} {'ours 256²':>10s} {'cv 256²':>8s} | "
           f"{'thesis 128²':>11s} {'ours 128²':>10s} {'cv 128²':>8s} | {'ours 40²':>9s} {'cv 40²':>7s}")
    print(hdr)
    print("-" * len(hdr))
    for r in ["acquire image", "transfer data"]:
        t = THESIS[r]
        print(f"{r:22s} | {t[0]:>8d} ms {'(sim)':>10s} {'':>8s} | {t[1]:>8d} ms {'(sim)':>10s} {'':>8s} | {'':>9s} {'':>7s}")
    for r in rows:
        t = THESIS.get(r)
        th = (f"{t[0]:>8d} ms", f"{t[1]:>8d} ms") if t else ("—".rjust(11), "—".rjust(11))
        a, b, cwin = res["256×256", r], res["128×128", r], res["40×40 window", r]
        print(f"{r:22s} | {th[0]:>11s} {a[0]:>7.1f} µs {b_(a[1])} | {th[1]:>11s} {b[0]:>7.1f} µs {b_(b[1])} | "
              f"{cwin[0]:>6.1f} µs {cwin[1]:>5.1f} µs")
    print()
    for name, _, _ in cases:
        to, tc = res[name, "total"]
        n, k = res[name, "objects"]
        print(f"{name:13s}: ours {to / 1000:.3f} ms/frame ({1e6 / to:,.0f} frames/s), OpenCV {tc / 1000:.3f} ms; "
              f"ours/OpenCV = {to / tc:.2f}; thesis speed-up ×{(THESIS['total'][0 if '256' in name else 1] * 1000) / to:,.0f} "
              f"(processing only vs the thesis's total); {n} object(s), {k} corners")
    rendered = rendered_frame()
    if rendered is not None:
        o, c = ours_stages(rendered, None)["total"], opencv_stages(rendered, None)["total"]
        to_r, tc_r = math.inf, math.inf
        for _ in range(max(args.repeat // 4, 3)):
            to_r = min(to_r, best(o, 1, 10))
            tc_r = min(tc_r, best(c, 1, 10))
        n = len(analyse(rendered).objects)
        print(f"{'cell frame 512²':13s}: ours {to_r / 1000:.3f} ms/frame ({1e6 / to_r:,.0f} frames/s), OpenCV "
              f"{tc_r / 1000:.3f} ms; ours/OpenCV = {to_r / tc_r:.2f}; {n} object(s) (somass render --seed 1 --grey)")
    print()
    calls = args.repeat * args.per
    print(f"CPU time per frame (time.process_time over {calls} calls each, ours then OpenCV, twice):")
    for name, img, w in cases:
        o, c = ours_stages(img, w)["total"], opencv_stages(img, w)["total"]
        co = min(cpu(o, calls), cpu(o, calls))
        cc = min(cpu(c, calls), cpu(c, calls))
        print(f"{name:13s}: ours {co:7.1f} µs, OpenCV {cc:6.1f} µs; ours/OpenCV = {co / cc:.2f}")
    to, tc = res["256×256", "total"]
    print()
    print(f"goal: whole pipeline at 256×256 ≤ 1 ms: {'met' if to <= 1000 else 'NOT met'} ({to / 1000:.3f} ms)")
    print(f"goal: within 1.5× of the OpenCV pipeline: {'met' if to <= 1.5 * tc else 'NOT met'} ({to / tc:.2f}×)")
    return 0


def rendered_frame():
    """The grey start frame of the default cell, seed 1 (what ``somass render --seed 1 --grey`` writes), or None."""
    try:
        from sim.snapshot import start_frame
    except ImportError:
        return None
    return start_frame(None, 1, "camera", colour=False)


def b_(t: float) -> str:
    return f"{t:>5.1f} µs"


if __name__ == "__main__":
    raise SystemExit(main())
