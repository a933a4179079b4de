"""``somass trials report DB --html FILE``: every stored series of trials on one self-contained page (§4.1.4).

What a researcher needs to judge a behaviour's reliability at a glance: the
verified rate of each series (plan, cell, faults) with its 95 % Wilson
interval, the failure taxonomy, how far each part ended from where the
figure wants it (position and yaw error), how long the trials took in
simulated time, and every failed seed with the command that reproduces it.
"""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any, Sequence

from somass.trials import summary
from somass.trials.db import Row
from somass.trials.html import Raw, esc, figure_img, page, pyplot, table
from somass.trials.spec import TrialSpec

#: Bins of the sim-time histogram.
SIM_TIME_BINS = 30


def series_title(s: dict[str, Any]) -> str:
    """One line naming a series: plan, cell, figure, disturbance, faults."""
    bits = [f"plan {s['plan']}", f"cell {s['cell'] or 'default'}"]
    if s.get("shape"):
        bits.append(f"figure {s['shape']}")
    if s.get("disturbance"):
        bits.append(f"disturbance ±{s['disturbance'][0]:g} mm ±{s['disturbance'][1]:g}°")
    bits.append("faults " + (", ".join(s["faults"]) if s["faults"] else "none"))
    return "; ".join(bits)


def _label(s: dict[str, Any]) -> str:
    plan = Path(s["plan"]).stem
    f = ",".join(s["faults"]) if s["faults"] else "no fault"
    return f"{plan} / {s['cell'] and Path(s['cell']).stem or 'default'} / {f}"


def _command(s: dict[str, Any], seed: int) -> str:
    spec = TrialSpec(s["plan"], s["cell"], s["shape"], tuple(s["disturbance"]) if s["disturbance"] else None,
                     tuple(s["faults"]), s["yaw"], "", "", None, s["version"])
    return spec.run_command(seed)


def _rate_plot(groups: Sequence[tuple[dict, dict]]) -> str:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 0.6 + 0.45 * len(groups)))
    for i, (s, summ) in enumerate(groups):
        lo, hi = summ["interval"]
        ax.errorbar([summ["rate"]], [i], xerr=[[summ["rate"] - lo], [hi - summ["rate"]]], fmt="o", capsize=4)
    ax.set_yticks(range(len(groups)), [_label(s) for s, _ in groups])
    ax.set_xlim(0, 1.02)
    ax.invert_yaxis()
    ax.set_xlabel("verified rate (95 % Wilson interval)")
    ax.grid(axis="x", alpha=0.3)
    return figure_img(fig, "verified rate per series with its 95% Wilson interval")


def _error_plot(rows: Sequence[Row], title: str) -> str:
    plt = pyplot()
    pos: dict[str, list[float]] = defaultdict(list)
    yaw: dict[str, list[float]] = defaultdict(list)
    for r in rows:
        for name, p in r.parts.items():
            pos[name].append(float(p["position_error_mm"]))
            yaw[name].append(abs(float(p["yaw_error_deg"])))
    names = sorted(pos)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(8.0, 3.0))
    if names:
        a1.boxplot([pos[n] for n in names], tick_labels=names)
        a2.boxplot([yaw[n] for n in names], tick_labels=names)
    a1.set_ylabel("position error (mm)")
    a2.set_ylabel("|yaw error| (deg)")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return figure_img(fig, f"position and yaw error per part: {title}")


def _sim_time_plot(rows: Sequence[Row], title: str) -> str:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 2.6))
    ok = [r.sim_time_s for r in rows if r.verified]
    bad = [r.sim_time_s for r in rows if not r.verified]
    ax.hist([ok, bad], bins=SIM_TIME_BINS, stacked=True, label=["verified", "failed"], color=["#4a4", "#c44"])
    ax.set_xlabel("sim time per trial (s)")
    ax.set_ylabel("trials")
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    return figure_img(fig, f"sim time histogram: {title}")


def render(groups: Sequence[tuple[dict, Sequence[Row]]], db: str) -> str:
    """The report's HTML for *groups* of (series, stored rows)."""
    summs = [(s, summary.summarise(rows, db=db)) for s, rows in groups]
    body = [f"<h1>Trials: {esc(Path(db).name)}</h1>",
            f"<p>{len(groups)} series, {sum(len(r) for _, r in groups)} trials, from <code>{esc(db)}</code>.</p>"]
    rows_html = []
    for s, summ in summs:
        lo, hi = summ["interval"]
        rows_html.append((series_title(s), summ["n"], summ["verified"], f"{100 * summ['rate']:.1f} %",
                          f"{100 * lo:.1f} – {100 * hi:.1f} %", f"{summ['sim_time_s_median']:.1f}",
                          f"{summ['sim_time_s_p95']:.1f}", f"{summ['wall_time_s_median']:.2f}",
                          f"{summ['wall_time_s_p95']:.2f}"))
    body.append("<h2>Summary</h2>")
    body.append(table(("series", "n", "verified", "rate", "95 % Wilson", "sim s median", "sim s p95",
                       "wall s median", "wall s p95"), rows_html, cls="summary", num=(1, 2, 3, 5, 6, 7, 8)))
    for s, summ in summs:
        body.append(f"<p class=\"verdict {'ok' if summ['verified'] == summ['n'] else 'bad'}\">"
                    f"{esc(_label(s))}: verified {summ['verified']} of {summ['n']}</p>")
    body.append("<h2>Plots</h2>")
    body.append(_rate_plot(summs))
    for s, rows in groups:
        body.append(_error_plot(rows, _label(s)))
        body.append(_sim_time_plot(rows, _label(s)))
    body.append("<h2>Failure taxonomy</h2>")
    tax = []
    for s, summ in summs:
        for g in summ["failures"]:
            tax.append((_label(s), g["module"], g["assumption"], g["count"], f"{100 * g['share']:.1f} %",
                        " ".join(map(str, g["seeds"]))))
    body.append(table(("series", "module", "assumption", "count", "share", "seeds"), tax, cls="taxonomy", num=(3, 4))
                if tax else "<p>No failures.</p>")
    body.append("<h2>Failed seeds</h2>")
    failed = []
    for s, rows in groups:
        for r in rows:
            if not r.verified:
                failed.append((_label(s), r.seed, r.module or "", r.message or "", Raw(f"<code>{esc(_command(s, r.seed))}</code>")))
    body.append(table(("series", "seed", "module", "message", "reproduce"), failed, cls="failed", num=(1,))
                if failed else "<p>None.</p>")
    return page(f"somass trials: {Path(db).name}", "\n".join(body))


def write_trials_report(path: str, groups: Sequence[tuple[dict, Sequence[Row]]], db: str) -> None:
    """Write the report atomically (the old file or the whole new one)."""
    from somass.atomic import write_text

    write_text(path, render(groups, str(Path(db).resolve())))
