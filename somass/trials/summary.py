"""What a series of trials shows: k of n verified with a Wilson interval, times, and a failure taxonomy (§4.1.4).

The thesis reports reliability as a count ("517 assemblies ... failed 2.3 %",
§4.1.4).  A count from a few hundred trials needs its uncertainty: the 95 %
Wilson score interval, which (unlike the normal approximation) stays inside
[0, 1] and behaves at 0 of n and n of n (Wilson 1927; Brown, Cai & DasGupta
2001).

The taxonomy groups failed trials by the module that failed and by the
assumption it said broke (the message with its numbers stripped,
:func:`somass.trials.outcome.assumption`), with their seeds, so a user can
re-run any one with ``somass run PLAN --seed K``.
"""
from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass
from typing import Any, Iterable, Sequence

from somass.trials.db import Row
from somass.trials.outcome import assumption

#: The normal quantile of a two-sided 95 % interval.
Z95 = 1.959963984540054
#: Seeds listed per taxonomy row in the text summary (all of them are in the JSON and the HTML).
SEEDS_SHOWN = 12


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of *k* successes in *n* trials; (0, 1) for n = 0."""
    if n <= 0:
        return (0.0, 1.0)
    p = k / n
    d = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z / d * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n))
    return (max(0.0, centre - half), min(1.0, centre + half))


def quantile(values: Sequence[float], q: float) -> float | None:
    """The *q* quantile with linear interpolation between order statistics (numpy's default); None if empty."""
    v = sorted(values)
    if not v:
        return None
    pos = q * (len(v) - 1)
    lo = math.floor(pos)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (pos - lo)


@dataclass(frozen=True)
class FailureGroup:
    module: str
    assumption: str
    count: int
    share: float
    seeds: tuple[int, ...]

    def as_dict(self) -> dict[str, Any]:
        return {"module": self.module, "assumption": self.assumption, "count": self.count,
                "share": round(self.share, 4), "seeds": list(self.seeds)}


def taxonomy(rows: Iterable[Row]) -> list[FailureGroup]:
    """Failed trials grouped by (module, assumption), most frequent first; share is of all trials."""
    rows = list(rows)
    groups: dict[tuple[str, str], list[int]] = defaultdict(list)
    for r in rows:
        if r.verified:
            continue
        module = r.module or "score"
        groups[(module, assumption(r.message or "not verified"))].append(r.seed)
    n = len(rows)
    out = [FailureGroup(m, a, len(s), len(s) / n if n else 0.0, tuple(sorted(s))) for (m, a), s in groups.items()]
    return sorted(out, key=lambda g: (-g.count, g.module, g.assumption))


def summarise(rows: Sequence[Row], db: str | None = None, elapsed: float | None = None) -> dict[str, Any]:
    """The summary of *rows* (``--json``'s last line): counts, interval, times, failures, throughput."""
    n = len(rows)
    k = sum(1 for r in rows if r.verified)
    lo, hi = wilson(k, n)
    sims = [r.sim_time_s for r in rows]
    walls = [r.wall_time_s for r in rows]
    if elapsed is None and n > 1:
        fins = [r.finished for r in rows]
        span = max(fins) - min(fins)
        # n trials finishing over span seconds: the first one's own time is not in the span
        elapsed = span + (quantile(walls, 0.5) or 0.0)
    out: dict[str, Any] = {
        "n": n, "verified": k, "rate": round(k / n, 4) if n else None,
        "interval": [round(lo, 4), round(hi, 4)],
        "sim_time_s_median": _r(quantile(sims, 0.5)), "sim_time_s_p95": _r(quantile(sims, 0.95)),
        "wall_time_s_median": _r(quantile(walls, 0.5)), "wall_time_s_p95": _r(quantile(walls, 0.95)),
        "throughput_per_s": round(n / elapsed, 3) if elapsed and n else None,
        "failures": [g.as_dict() for g in taxonomy(rows)],
        "db": db,
    }
    return out


def _r(v: float | None) -> float | None:
    return None if v is None else round(v, 3)


def _pct(v: float) -> str:
    return f"{100.0 * v:.1f} %"


def text(s: dict[str, Any], commands: dict[str, str] | None = None) -> str:
    """The summary as a user reads it at the end of ``somass trials`` (and in ``somass trials report``)."""
    lines = []
    n = s["n"]
    if n == 0:
        return "no trials stored for this series"
    lo, hi = s["interval"]
    lines.append(f"verified {s['verified']} of {n} ({_pct(s['rate'])}); 95 % Wilson interval {_pct(lo)} – {_pct(hi)}")
    lines.append(f"sim time per trial: median {s['sim_time_s_median']:.1f} s, p95 {s['sim_time_s_p95']:.1f} s; "
                 f"wall time per trial: median {s['wall_time_s_median']:.2f} s, p95 {s['wall_time_s_p95']:.2f} s")
    if s.get("throughput_per_s"):
        lines.append(f"throughput: {s['throughput_per_s']:.2f} trials/s")
    fails = s["failures"]
    if fails:
        lines.append("failures by module and assumption:")
        lines.append(f"  {'count':>5} {'share':>7}  {'module':18} assumption  [seeds]")
        for g in fails:
            seeds = g["seeds"]
            shown = " ".join(map(str, seeds[:SEEDS_SHOWN])) + (" …" if len(seeds) > SEEDS_SHOWN else "")
            lines.append(f"  {g['count']:5d} {_pct(g['share']):>7}  {g['module']:18} {g['assumption']}  [{shown}]")
        if commands:
            first = fails[0]["seeds"][0]
            lines.append(f"re-run one: {commands.get(first) or ''}")
    else:
        lines.append("failures: none")
    return "\n".join(lines)
