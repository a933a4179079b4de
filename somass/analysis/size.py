"""The size of the system beside the thesis's (thesis §7.8).

§7.8 gives "an idea about the complexity of the system" in lines of code by
part: planner, behavioural modules, visual routines, robot control.  Ours
are counted the same way, as physical lines of the Python source of each
part.  The robot control of a simulated cell is the device protocols plus
the simulated robots and grippers; the simulator's sources are handed in by
the caller (the composition root), so nothing here imports it.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from somass.analysis.thesis import SIZES

#: Our parts, each as (name, the thesis's part it compares with, paths relative to the somass package).
SOMASS_PARTS: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("planner", "planner", ("planner",)),
    ("behavioural modules", "behavioural modules", ("modules",)),
    ("visual routines", "visual routines", ("vision",)),
    ("robot control: device protocols", "robot control", ("devices.py",)),
    ("plan language and interpreter", "", ("lang", "interpreter.py")),
)
#: The simulator's files that are robot control (the robots, the head, the fingers, the sweeping edge).
SIM_ROBOT_CONTROL: tuple[str, ...] = ("adept.py", "rtx.py", "head.py", "jaw.py", "grabber.py", "pushers.py")


@dataclass(frozen=True)
class SizeRow:
    part: str
    lines: int
    files: int
    thesis_part: str    #: the §7.8 row it compares with ("" for none)


def _count(paths) -> tuple[int, int]:
    files = 0
    lines = 0
    for p in paths:
        for f in sorted(p.rglob("*.py")) if p.is_dir() else ([p] if p.is_file() else []):
            files += 1
            with open(f, "rb") as fh:
                lines += sum(1 for _ in fh)
    return lines, files


def sizes(somass_root: Path, sim_root: Path | None = None) -> tuple[SizeRow, ...]:
    """Lines of code by part; *sim_root* adds the simulated robot control and the rest of the simulator."""
    rows = []
    counted: set[Path] = set()
    for name, thesis_part, rel in SOMASS_PARTS:
        paths = [somass_root / r for r in rel]
        counted |= {p.resolve() for p in paths}
        lines, files = _count(paths)
        rows.append(SizeRow(name, lines, files, thesis_part))
    rest = [p for p in sorted(somass_root.iterdir()) if p.resolve() not in counted and
            (p.is_dir() and p.name != "__pycache__" or p.suffix == ".py")]
    lines, files = _count(rest)
    rows.append(SizeRow("the rest of somass (command line, runs, trials, registry, analysis, cell files)",
                        lines, files, ""))
    if sim_root is not None:
        robots = [sim_root / f for f in SIM_ROBOT_CONTROL]
        lines, files = _count(robots)
        rows.append(SizeRow("robot control: the simulated robots, head, fingers and edge", lines, files,
                            "robot control"))
        others = [p for p in sorted(sim_root.glob("*.py")) if p.name not in SIM_ROBOT_CONTROL]
        lines, files = _count(others)
        rows.append(SizeRow("the rest of the simulated cell (world, contact, cameras, rendering, scoring)",
                            lines, files, ""))
    return tuple(rows)


def thesis_by_part() -> dict[str, int]:
    """§7.8's lines by part, the languages added up (behavioural modules: 1,300 PROLOG + 3,400 C)."""
    out: dict[str, int] = {}
    for part, _, n in SIZES:
        out[part] = out.get(part, 0) + n
    return out


def plan_lines(paths) -> tuple[int, int]:
    """(plans, lines) of the plans analysed, beside §7.8's 6 plans and 502 lines."""
    return len(paths), sum(len(Path(p).read_text(encoding="utf-8").splitlines()) for p in paths)
