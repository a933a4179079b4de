"""``somass run PLAN --report run.html``: one run on one self-contained page (thesis §4.1.3, §4.7, §7.2).

What a user needs to see why a run went as it did: the verdict, where each
part ended against the figure, every module call in order (the sub-calls a
module made through the context nested under it, with their sim times), and
at each plan line what the cameras saw — the overview of the cell and the
module's own cameras — with the sim time, the line and the module written
on the picture.

The pictures come from the composition root (``somass/cli.py``) as a
callback returning BGR arrays, taken by observers that do not disturb the run
(:mod:`sim.keyframes`); this module only encodes and lays them out.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

from somass.trials.html import Raw, esc, figure_img, page, png_data_uri, pyplot, table

#: Keyframes are shrunk to this width (px) before they are embedded: a plan of 40 lines stays a few MB.
KEYFRAME_WIDTH = 320
#: JPEG quality of an embedded keyframe (a picture to look at, not to measure).
JPEG_QUALITY = 80
#: The overlay's text height as a share of the picture's height.
OVERLAY_SCALE = 0.045

_CALL = re.compile(r"^\s*call\s+([A-Za-z_][\w-]*)", re.IGNORECASE)


def line_module(text: str) -> str:
    """The module a plan line calls (``CALL reach(b4.get)`` → ``reach``), or ``""``."""
    m = _CALL.match(text)
    return m.group(1) if m else ""


@dataclass
class Keyframe:
    """The cameras' views just before plan line ``line`` ran (None: the start, or the end of the run)."""

    line: int | None
    sim_time_s: float | None
    text: str
    images: dict[str, bytes]     #: camera name → JPEG


@dataclass
class KeyframeLog:
    """Collects a keyframe per executed plan line from *take* (``() -> {camera: BGR array}``)."""

    take: Callable[[], dict[str, Any]]
    frames: list[Keyframe] = field(default_factory=list)

    def capture(self, line: int | None, sim_time_s: float | None, text: str) -> None:
        import cv2

        shots = {}
        for name, img in self.take().items():
            h, w = img.shape[:2]
            small = cv2.resize(img, (KEYFRAME_WIDTH, max(1, round(h * KEYFRAME_WIDTH / w))),
                               interpolation=cv2.INTER_AREA)
            when = f"t={sim_time_s:.1f}s" if sim_time_s is not None else "t=0"
            label = f"{when}  line {line}  {line_module(text) or text[:24]}" if line is not None else f"{when}  {text}"
            _overlay(small, label, name)
            ok, buf = cv2.imencode(".jpg", small, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
            if ok:
                shots[name] = buf.tobytes()
        self.frames.append(Keyframe(line, sim_time_s, text, shots))


def _overlay(img, label: str, camera: str) -> None:
    import cv2

    h = img.shape[0]
    scale = max(0.3, OVERLAY_SCALE * h / 22.0)
    th = int(round(22 * scale)) + 6
    cv2.rectangle(img, (0, 0), (img.shape[1], th), (0, 0, 0), -1)
    cv2.putText(img, f"{label}  [{camera}]", (4, th - 6), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 1,
                cv2.LINE_AA)


def _verdict(rep: dict) -> tuple[str, bool]:
    if rep.get("error"):
        return f"FAILED at {rep['error']}", False
    if rep.get("parts"):
        if rep.get("verified"):
            return f"verified: the assembly is the target figure ({len(rep['parts'])} parts in place)", True
        return "NOT verified: " + "; ".join(rep.get("reasons") or ["the assembly is not the figure"]), False
    return "done: the plan ran without error (it has no target to score against)", True


def _call_label(rec: dict) -> str:
    t0, t1 = rec.get("sim_time"), rec.get("sim_end")
    when = f"{t0:8.2f}–{t1:8.2f} s" if t0 is not None and t1 is not None else "         ?"
    res = rec.get("result")
    failed = isinstance(res, dict) and "failed" in res
    tail = f"  FAILED: {res['failed']}" if failed else ""
    return f"{when}  line {rec.get('line')}  {rec.get('module')}{tail}"


def _calls_html(records: Sequence[dict]) -> str:
    items = []
    for r in records:
        sub = r.get("calls") or []
        cls = " class=\"failed\"" if isinstance(r.get("result"), dict) and "failed" in r["result"] else ""
        if sub:   # the sub-calls folded under their caller, open where something failed
            open_ = " open" if cls else ""
            items.append(f"<li{cls}><details{open_}><summary>{esc(_call_label(r))} ({_count(sub)} sub-calls)</summary>"
                         f"{_calls_html(sub)}</details></li>")
        else:
            items.append(f"<li{cls}>{esc(_call_label(r))}</li>")
    return "<ul class=\"calls\">" + "".join(items) + "</ul>"


def _count(records: Sequence[dict]) -> int:
    return sum(1 + _count(r.get("calls") or []) for r in records)


def _timeline_plot(records: Sequence[dict]) -> str:
    plt = pyplot()
    mods = sorted({r["module"] for r in records})
    colour = {m: plt.get_cmap("tab20")(i % 20) for i, m in enumerate(mods)}
    fig, ax = plt.subplots(figsize=(8.0, 0.8 + 0.3 * len(mods)))
    for r in records:
        t0, t1 = r.get("sim_time"), r.get("sim_end")
        if t0 is None or t1 is None:
            continue
        ax.barh(mods.index(r["module"]), max(t1 - t0, 0.05), left=t0, color=colour[r["module"]])
    ax.set_yticks(range(len(mods)), mods)
    ax.invert_yaxis()
    ax.set_xlabel("sim time (s)")
    ax.set_title("module calls of the plan (top level)", fontsize=9)
    return figure_img(fig, "timeline of the module calls")


def render(rep: dict, trace: Sequence[dict], frames: Sequence[Keyframe], command: str) -> str:
    verdict, good = _verdict(rep)
    body = [f"<h1>somass run: {esc(rep.get('plan'))}, seed {esc(rep.get('seed'))}</h1>",
            f"<p><code>{esc(command)}</code></p>",
            f"<p class=\"verdict {'ok' if good else 'bad'}\">{esc(verdict)}</p>",
            f"<p>sim time {rep.get('sim_time_s', 0):.2f} s, wall time {rep.get('wall_time_s', 0):.2f} s, "
            f"{rep.get('lines_executed')} plan lines, {_count(trace)} module calls.</p>"]
    if rep.get("events"):
        body.append("<h2>Events</h2>")
        body.append(table(("time s", "kind", "part", "detail"),
                          [(f"{e['time_s']:.2f}", e["kind"], e["part"], e["detail"]) for e in rep["events"]],
                          cls="events", num=(0,)))
    body.append("<h2>Parts</h2>")
    if rep.get("parts"):
        rows = [(name, "yes" if p["in_place"] else "NO", f"{p['position_error_mm']:.2f}", f"{p['yaw_error_deg']:.2f}",
                 " ".join("(" + ",".join(str(v) for v in c) + ")" for c in p["cells"]))
                for name, p in sorted(rep["parts"].items())]
        body.append(table(("part", "in place", "error mm", "yaw deg", "cells"), rows, cls="parts", num=(2, 3)))
    else:
        body.append("<p>No target figure: nothing to score.</p>")
    if rep.get("measures"):   # chapter 6's cell: the gaps before release (§6.9), from the truth
        from somass.run.text import MEASURES, measure_value

        order = {k: i for i, k in enumerate(MEASURES)}
        body.append("<h2>Measured from the truth</h2>")
        body.append(table(("measure", "value"), [(MEASURES.get(k, k), measure_value(k, v)) for k, v in
                                                  sorted(rep["measures"].items(), key=lambda kv: order.get(kv[0], 99))],
                          cls="measures", num=(1,)))
    body.append("<h2>Timeline</h2>")
    if trace:
        body.append(_timeline_plot(trace))
        body.append(_calls_html(trace))
    else:
        body.append("<p>No module was called.</p>")
    body.append("<h2>Keyframes</h2>")
    for k in frames:
        figs = "".join(f"<figure><img class=\"keyframe\" alt=\"{esc(name)} at {esc(k.text[:40])}\" "
                       f"src=\"{png_data_uri(data, 'image/jpeg')}\"><figcaption>{esc(name)}</figcaption></figure>"
                       for name, data in k.images.items())
        when = f"t = {k.sim_time_s:.2f} s" if k.sim_time_s is not None else "t = 0"
        what = f"before line {k.line}: <code>{esc(k.text)}</code>" if k.line is not None else esc(k.text)
        body.append(f"<div class=\"keyframe-line\"><h3>{esc(when)}, {what}</h3>"
                    f"<div class=\"frames\">{figs}</div></div>")
    return page(f"somass run {rep.get('plan')} seed {rep.get('seed')}", "\n".join(body))


def write_run_report(path: str, rep: dict, trace: Sequence[dict], frames: Sequence[Keyframe], command: str) -> None:
    from somass.atomic import write_text

    write_text(path, render(rep, trace, frames, command))


__all__ = ["KeyframeLog", "Raw", "line_module", "render", "write_run_report"]
