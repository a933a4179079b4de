"""The corner filter, corner(w, a, t, e), and the edge lists between corners (thesis §8.5).

After Malcolm (1983), *The outline corner filter*: imagine a worm of 2w
boundary points crawling round the outline, head at P_n, middle at P_{n−w},
tail at P_{n−2w}.  Its second difference

    D_n = |P_n − 2 P_{n−w} + P_{n−2w}|                    (8.21)

is zero along a straight edge and large at a corner, and the worm's middle is
where a corner is reported.  Three kinds of corner:

* **sharp** — where D rises above ``a``, the local maximum of D before it
  falls back to ≤ ``a`` (figure 8-7);
* **curve** — on a slowly turning curve, where the accumulated change
  T_n = Σ D since the last corner p exceeds ``t`` (T is held at 0 until the
  worm has left the last corner, n > p + 2w);
* **deviation** — where the outline strays from the straight line from the
  last corner to the head: O, the boundary point midway between P_p and P_n,
  lies more than ``e`` from M, the midpoint of the chord (figure 8-8).

The thesis ran w = 10, a = 7 and sharp corners only (t and e arbitrarily
large), since the features of interest — the top edges of cubes — are sharp
corners.  Those are the defaults.  The sharp filter is vectorised; curve and
deviation corners depend on the last corner reported and are found by a
sequential pass, run only when ``t`` or ``e`` is finite.

Boundaries are closed, so the worm wraps round the list.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

W_DEFAULT, A_DEFAULT = 10, 7.0


class Edge(NamedTuple):
    """A straight edge between two consecutive corners of an outline (§8.5, "corners linked by straight lines")."""

    start: tuple[int, int]   #: (x, y) of the corner it leaves
    end: tuple[int, int]     #: (x, y) of the corner it reaches (boundary order: object on the right)
    i0: int                  #: index of ``start`` in the boundary list
    i1: int                  #: index of ``end`` in the boundary list

    @property
    def length(self) -> float:
        return math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1])

    @property
    def angle_deg(self) -> float:
        """Direction start → end, degrees from +x towards +y (down), in (−180, 180]."""
        return math.degrees(math.atan2(self.end[1] - self.start[1], self.end[0] - self.start[0]))

    @property
    def midpoint(self) -> tuple[float, float]:
        return (0.5 * (self.start[0] + self.end[0]), 0.5 * (self.start[1] + self.end[1]))

    def as_dict(self) -> dict:
        return {"start": list(self.start), "end": list(self.end), "length": round(self.length, 3),
                "angle_deg": round(self.angle_deg, 3)}


def curvature(boundary: np.ndarray, w: int = W_DEFAULT) -> np.ndarray:
    """D at every boundary point taken as the worm's middle: |P_{m+w} − 2P_m + P_{m−w}| (8.21), cyclic."""
    b = np.asarray(boundary)
    p = b.astype(np.float64)
    n = p.shape[0]
    if n == 0:
        return np.zeros(0)
    if n >= w:                                            # the list wrapped by w at each end
        ext = np.concatenate((p[n - w:], p, p[:w]))
    else:
        ext = p.take(np.arange(-w, n + w) % n, axis=0)
    d = ext[2 * w:] + ext[:n] - 2.0 * p
    if b.dtype.kind in "iu":
        d *= d                  # integer points: every sum is exact, so any order gives einsum's result
        return np.sqrt(d[:, 0] + d[:, 1])
    return np.sqrt(np.einsum("ij,ij->i", d, d))


def corner(boundary: np.ndarray, w: int = W_DEFAULT, a: float = A_DEFAULT,
           t: float = math.inf, e: float = math.inf) -> np.ndarray:
    """The corner filter corner(w, a, t, e) of §8.5: indices of corner points, in boundary order.

    Args:
        boundary: N×2 closed boundary list (from the tracer).
        w: the worm's half length, the smoothing interval (thesis: 10).
        a: threshold on D for sharp corners (thesis: 7).
        t: threshold on the accumulated change for curve corners (thesis: off).
        e: threshold on the deviation for deviation corners (thesis: off).

    Returns:
        sorted ``int`` array of indices into *boundary*.  An outline shorter than
        2w + 1 points is too small for the worm and has no corners.
    """
    b = np.asarray(boundary)
    n = b.shape[0]
    if w < 1:
        raise ValueError(f"worm size w must be ≥ 1, not {w}")
    if n < 2 * w + 1:
        return np.zeros(0, dtype=np.int64)
    D = curvature(b, w)
    if math.isinf(t) and math.isinf(e):
        return _sharp(D, a, w)
    return _sequential(b, D, w, a, t, e)


def _sharp(D: np.ndarray, a: float, w: int) -> np.ndarray:
    """Local maxima of D over each run where D > a (figure 8-7), on a cyclic list.

    The runs come from the transitions of ``D > a`` (one vectorised
    comparison); each run's maximum is the first largest D in it.
    """
    above = D > a
    n = D.size
    t = (np.flatnonzero(above[1:] != above[:-1]) + 1).tolist()
    first = bool(above[0])
    if first != bool(above[-1]):
        t.insert(0, 0)                                  # a run starts or ends at the wrap
    if not t:
        return np.array([int(np.argmax(D))]) if first else np.zeros(0, dtype=np.int64)
    if bool(above[t[0]]):                               # D rises above a at t[0]
        starts, ends = t[0::2], t[1::2]
    else:                                               # the first run wraps round the end
        starts, ends = t[1::2], t[2::2] + [t[0] + n]
    peaks = []
    for st, en in zip(starts, ends):
        if en <= n:
            peaks.append(st + int(D[st:en].argmax()))
        else:
            seg = np.concatenate((D[st:], D[:en - n]))
            peaks.append((st + int(seg.argmax())) % n)
    peaks.sort()
    return _merge(peaks, D, max(1, w // 2))


def _merge(idx, D: np.ndarray, gap: int) -> np.ndarray:
    """Keep one corner (the larger D) of any two within *gap* points: noise splits one corner's run in two."""
    keep = [int(i) for i in idx]
    if len(keep) < 2:
        return np.asarray(keep, dtype=np.int64)
    n = D.size
    ring = keep + [keep[0] + n]
    if min(ring[i + 1] - ring[i] for i in range(len(keep))) > gap:
        return np.asarray(keep, dtype=np.int64)
    changed = True
    while changed and len(keep) > 1:
        changed = False
        for i in range(len(keep)):
            j = (i + 1) % len(keep)
            if i == j:
                break
            d = (keep[j] - keep[i]) % n
            if d <= gap:
                drop = j if D[keep[i]] >= D[keep[j]] else i
                keep.pop(drop)
                changed = True
                break
    return np.array(sorted(keep), dtype=np.int64)


def _sequential(b: np.ndarray, D: np.ndarray, w: int, a: float, t: float, e: float) -> np.ndarray:
    """The worm's crawl with all three kinds of corner (§8.5); sequential because p moves."""
    n = b.shape[0]
    s = int(np.argmin(D))               # start on the straightest point
    P = np.roll(b.astype(np.float64), -s, axis=0)
    Dm = np.roll(D, -s)
    out: list[int] = []
    p = 0                               # the last reported corner (the start is the reference, not a corner)
    acc = 0.0
    run_best = -1
    for m in range(n):                  # m is the worm's middle; its head is m + w
        if Dm[m] > a:
            if run_best < 0 or Dm[m] > Dm[run_best]:
                run_best = m
            continue
        if run_best >= 0:               # a sharp run has ended: report its maximum
            out.append(run_best)
            p, acc, run_best = run_best, 0.0, -1
            continue
        if m > p + w:                   # the worm has left the last corner (head > p + 2w)
            acc += Dm[m]
            if acc > t:
                out.append(m)
                p, acc = m, 0.0
                continue
        head = m + w
        if head - p >= 2 and head < n + p:
            hp = head % n
            o = P[((p + head) // 2) % n]
            mid = 0.5 * (P[p] + P[hp])
            if math.hypot(o[0] - mid[0], o[1] - mid[1]) > e:
                out.append(m)
                p, acc = m, 0.0
    if run_best >= 0:
        out.append(run_best)
    idx = (np.array(sorted(set(out)), dtype=np.int64) + s) % n
    idx.sort()
    return _merge(idx, D, max(1, w // 2))


def edges(boundary: np.ndarray, corner_idx: np.ndarray) -> list[Edge]:
    """The edge list: consecutive corners joined by straight lines, closing the outline (§8.5)."""
    idx = [int(i) for i in corner_idx]
    if len(idx) < 2:
        return []
    pts = [(int(x), int(y)) for x, y in np.asarray(boundary)[idx].tolist()]
    nxt = pts[1:] + pts[:1]
    inx = idx[1:] + idx[:1]
    return [Edge(s, f, i, j) for s, f, i, j in zip(pts, nxt, idx, inx)]
