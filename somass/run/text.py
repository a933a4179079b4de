"""The lines ``somass run`` prints, made from the pipeline's values (the command only echoes them).

Kept byte for byte as ``somass run`` has always printed them: a header, one
row per executed line, then failure, events, the per-part table, the verdict
and the times.
"""
from __future__ import annotations

from somass.run.execute import LineRecord
from somass.run.prepare import PreparedRun
from somass.run.report import RunReport


def header_lines(prepared: PreparedRun) -> list[str]:
    """What the run is, then the column heads of the progress rows."""
    d = prepared.disturbance
    dist = "" if d is None else f", disturbance ±{d[0]:g} mm ±{d[1]:g} deg"
    reading = "the V+ way" if prepared.yaw_reading == "vplus" else "right-handed"
    return [f"run {prepared.plan_path}: cell {prepared.cell_label}, seed {prepared.seed}{dist}, yaw read {reading}",
            f"{'line':>4} {'sim s':>8} {'wall s':>7}  statement"]


def line_row(rec: LineRecord) -> str:
    """One progress row: line number, simulated and wall seconds since the start, the statement."""
    sim = rec.sim_time_s
    return f"{rec.line:4d} {sim if sim is not None else float('nan'):8.2f} {rec.wall_time_s:7.2f}  {rec.text}"


def part_table(rep: RunReport) -> list[str]:
    """The per-part table: piece, in place, position and yaw error, the cells it fills."""
    rows = [f"{'part':5} {'piece':6} {'in place':8} {'error mm':>9} {'yaw deg':>8}  cells"]
    for p in sorted(rep.parts, key=lambda p: p.name):
        rows.append(f"{p.name:5} {p.piece:6} {'yes' if p.in_place else 'NO':8} "
                    f"{p.position_error_mm:9.2f} {p.yaw_error_deg:8.2f}  "
                    f"{' '.join('(' + ','.join(str(v) for v in c) + ')' for c in p.cells)}")
    return rows


#: how a run's truth measures are named for the user (somass.run.report.RunReport.measures)
MEASURES = {"gap_before_release_mm": "gap before release", "gap_at_visual_stop_mm": "gap at the visual stop",
            "stack_offset_mm": "top block's offset over the bottom one", "stack_yaw_deg": "its yaw from it"}


def measure_value(key: str, v: float | None) -> str:
    """A measure with its unit (the key's suffix: ``_mm``, ``_deg``)."""
    if v is None:
        return "none"
    return f"{v:.2f}°" if key.endswith("_deg") else f"{v:.2f} mm"


def measure_lines(rep: RunReport) -> list[str]:
    """The truth measured beyond the score, one line (chapter 6: the gaps before release, §6.9)."""
    if not rep.measures:
        return []
    order = {k: i for i, k in enumerate(MEASURES)}
    parts = [f"{MEASURES.get(k, k)} {measure_value(k, v)}"
             for k, v in sorted(rep.measures, key=lambda kv: order.get(kv[0], len(order)))]
    # the visual stop is none when the block below stopped the descent before the gap was seen closed
    return ["measured (truth): " + ", ".join(parts)]


def result_lines(rep: RunReport) -> list[str]:
    """Everything printed after the last progress row."""
    out = []
    if rep.error is not None:
        out.append(f"FAILED at {rep.error}")
    for e in rep.events:
        out.append(f"event: {e.part} toppled at {e.time_s:.2f} s ({e.detail})")
    if rep.scored:
        out += part_table(rep)
        if rep.verified:
            out.append(f"verified: the assembly is the target figure ({len(rep.parts)} parts in place)")
        else:
            out.append("NOT verified: " + "; ".join(rep.reasons or ["the plan stopped"]))
    elif rep.error is None:
        out.append("done: the plan ran without error (it has no target to score against)")
    out += measure_lines(rep)
    out.append(f"sim time {rep.sim_time:.2f} s, wall time {rep.wall_time:.2f} s")
    return out
