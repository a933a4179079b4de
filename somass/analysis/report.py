"""Chapter 7's analysis of the registry and some plans, as one value (thesis §7).

:func:`analyse` computes everything ``somass analyse`` prints: the
hierarchy and levels (§7.7, figure 7-5, appendix A.3), the classification
(figure 7-4), per plan the connections by parameter and through the world
(§7.2), the coupling, assumption and prior-knowledge tables (§7.3-7.5), the
reuse across families (§7.6), the sizes (§7.8) and the catalogue's lint
(§7.1).  The formats (:mod:`.markdown`, :meth:`Analysis.as_dict`) only
arrange it.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from somass.analysis.classify import Classified, classify
from somass.analysis.connections import Shared, WorldLink, shared, world_links
from somass.analysis.hierarchy import EdgeComparison, children, compare, cycles, levels, program_hierarchy
from somass.analysis.inside import Inside, inside
from somass.analysis.lint import Finding, lint
from somass.analysis.reuse import ReuseRow, reuse
from somass.analysis.size import SizeRow, plan_lines, sizes
from somass.analysis.thesis import A3
from somass.analysis.world import Missing, walk
from somass.lang import ast
from somass.registry import ModuleSpec, Registry


@dataclass(frozen=True)
class PlanAnalysis:
    """One plan: the modules it calls, their hierarchy, and its connections."""

    path: str
    name: str
    calls: int
    modules: tuple[str, ...]                           #: the modules it calls, in order of first call
    hierarchy: tuple[tuple[str, tuple[str, ...]], ...]
    shared: tuple[Shared, ...]
    links: tuple[WorldLink, ...]
    missing: tuple[Missing, ...]
    inside: tuple[Inside, ...] = ()                    #: the non-ground modules it calls, child by child (§7.3)


@dataclass(frozen=True)
class Analysis:
    modules: tuple[ModuleSpec, ...]
    levels: dict[str, int]
    classes: tuple[Classified, ...]
    plans: tuple[PlanAnalysis, ...]
    a3: dict[str, tuple[EdgeComparison, ...]]
    reuse: tuple[ReuseRow, ...]
    sizes: tuple[SizeRow, ...]
    plan_size: tuple[int, int]
    lint: tuple[Finding, ...]

    def as_dict(self) -> dict:
        def plan(p: PlanAnalysis) -> dict:
            return {
                "path": p.path, "name": p.name, "calls": p.calls, "modules": list(p.modules),
                "hierarchy": [{"module": m, "children": list(c)} for m, c in p.hierarchy],
                "shared": [{"location": s.location, "communicates": s.communicates,
                            "uses": [dataclasses.asdict(u) for u in s.uses]} for s in p.shared],
                "world_links": [dataclasses.asdict(link) for link in p.links],
                "missing": [{"line": m.call.line, "col": m.call.col, "module": m.call.module, "fact": m.fact,
                             "message": m.message()} for m in p.missing],
                "inside": [{"module": i.module, "links": [dataclasses.asdict(x) for x in i.links],
                            "unmet": [list(u) for u in i.unmet]} for i in p.inside],
            }

        return {
            "modules": [{**s.as_dict(), "level_number": self.levels.get(s.name)} for s in self.modules],
            "levels": self.levels,
            "classification": [dataclasses.asdict(c) for c in self.classes],
            "plans": [plan(p) for p in self.plans],
            "appendix_a3": {k: [dataclasses.asdict(e) for e in v] for k, v in self.a3.items()},
            "reuse": [dataclasses.asdict(r) for r in self.reuse],
            "sizes": [dataclasses.asdict(r) for r in self.sizes],
            "plan_size": {"plans": self.plan_size[0], "lines": self.plan_size[1]},
            "lint": [dataclasses.asdict(f) for f in self.lint],
        }


def analyse_plan(program: ast.Program, registry: Registry, name: str = "") -> PlanAnalysis:
    w = walk(program, registry)
    mods: list[str] = []
    for c in w.calls:
        if c.module not in mods:
            mods.append(c.module)
    kids = children(registry)
    return PlanAnalysis(program.path, name or Path(program.path).stem, len(w.calls), tuple(mods),
                        program_hierarchy(registry, mods), shared(w.calls), world_links(w), w.missing,
                        tuple(inside(registry, m) for m in mods if kids[m]))


def analyse(registry: Registry, programs: list[tuple[ast.Program, str]], somass_root: Path,
            sim_root: Path | None = None) -> Analysis:
    """The whole analysis of *registry* and the *programs* given as (parsed plan, name)."""
    plans = tuple(analyse_plan(p, registry, n) for p, n in programs)
    called = {m for p in plans for m in p.modules}
    lvl = levels(registry) if not cycles(registry) else {}
    return Analysis(
        modules=tuple(registry), levels=lvl, classes=classify(registry), plans=plans,
        a3={k: compare(registry, v) for k, v in A3.items() if any(p in registry for p, _ in v)},
        reuse=reuse(registry), sizes=sizes(somass_root, sim_root),
        plan_size=plan_lines([p.path for p, _ in programs if Path(p.path).is_file()]),
        lint=lint(registry, called),
    )
