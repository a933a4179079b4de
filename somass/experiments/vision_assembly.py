"""The reliability test of vision-guided assembly (thesis §4.7): planned figures assembled with reach, counted.

"We tested the complete assembly system for reliability by running the Soma
assembly 2 times for each of 6 plans, a total of 12 runs ... The parts were
placed by disturbing them from their nominal positions randomly within a
translational variation of 60 mm ... and an orientation variation of ± 15
degrees.  All runs were successful without a single failure" (§4.7).

Here the plans are the somass planner's, acquiring every part with ``reach``
(``somass plan SHAPE --acquire reach``): the chair and the other bundled
figures, in :data:`FIGURES` order.  Trial *i* assembles figure *i* mod *P*
with seed *S + i*, the parts disturbed ±30 mm and ±15° (:data:`DISTURBANCE`),
and is scored against its plan's ``somass-target`` header (every part in its
own cells).
The count of verified assemblies has a 95 % Wilson interval
(:func:`somass.trials.summary.wilson`), and the failures are grouped by the
module that failed and the assumption it named, as ``somass trials`` does.

Nothing here builds a cell: the composition root (``somass.cli``) hands in a
function that runs one plan on some seeds and returns each run's JSON summary.
"""
from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

from somass.experiments.stored import CommandError, stored
from somass.trials.outcome import assumption, outcome
from somass.trials.summary import wilson

#: The figures, the chair first (the thesis's plan56 builds it) and then the other bundled ones by name.
FIGURES = ("chair", "bathtub", "bench", "cube", "pyramid", "sofa", "steps", "tower")
#: How many plans the thesis ran (§4.7: "2 times for each of 6 plans").
THESIS_PLANS = 6
#: The thesis's count: 12 runs, 12 successful (§4.7).
THESIS_RUNS, THESIS_VERIFIED = 12, 12
#: ± mm and ± degrees the parts are disturbed from their nominal places (§4.7: "60 mm", "± 15 degrees").
DISTURBANCE = (30.0, 15.0)
#: The first seed of the series by default: the seeds no module was tuned on (diagnosis used 0-999).
FIRST_SEED = 1000

#: Runs assemblies: (the (seed, plan path) of each, in order; on_result) calls on_result(seed, the run's JSON
#: summary) for each as its run finishes (in any order).  Seeds are distinct (assembly i has seed S + i).
RunSeries = Callable[[Sequence[tuple[int, str]], Callable[[int, dict], None]], None]


def seed_trial(trial: Callable[[dict, int], dict], spec: dict, seed: int) -> dict:
    """One assembly of a mixed series: *spec* holds each seed's own series (``spec["by_seed"][str(seed)]``).

    Module-level, so ``functools.partial(seed_trial, trial)`` goes to a pool worker by reference: one pool
    runs every figure in the experiment's order, and a stopped experiment has done a prefix of it.
    """
    return trial(spec["by_seed"][str(seed)], seed)


@dataclass(frozen=True)
class Trial:
    """One assembly: which figure, which seed, and how it ended."""

    index: int
    figure: str
    seed: int
    verified: bool
    module: str | None
    message: str | None
    sim_time_s: float
    wall_time_s: float

    def as_dict(self) -> dict[str, Any]:
        return {"index": self.index, "figure": self.figure, "seed": self.seed, "verified": self.verified,
                "module": self.module, "message": self.message, "sim_time_s": round(self.sim_time_s, 3),
                "wall_time_s": round(self.wall_time_s, 3)}


def trial_from_result(index: int, figure: str, seed: int, result: dict) -> Trial:
    """A trial from its run's JSON summary (``somass run --json``)."""
    o = outcome(result)
    return Trial(index, figure, seed, o.verified, o.module, o.message, float(result.get("sim_time_s") or 0.0),
                 float(result.get("wall_time_s") or 0.0))


@dataclass(frozen=True)
class Report:
    trials: tuple[Trial, ...]
    figures: tuple[str, ...]
    cell: str = ""   #: the cell's name (its file's stem), for the table's heading

    def failures(self) -> list[dict[str, Any]]:
        """Failed trials by (module, assumption), most frequent first, with their seeds."""
        groups: dict[tuple[str, str], list[int]] = defaultdict(list)
        for t in self.trials:
            if not t.verified:
                groups[(t.module or "score", assumption(t.message or "not verified"))].append(t.seed)
        out = [{"module": m, "assumption": a, "count": len(s), "seeds": sorted(s)} for (m, a), s in groups.items()]
        return sorted(out, key=lambda g: (-g["count"], g["module"], g["assumption"]))

    def by_figure(self) -> dict[str, tuple[int, int]]:
        """figure -> (runs, verified)."""
        out = {f: [0, 0] for f in self.figures}
        for t in self.trials:
            out[t.figure][0] += 1
            out[t.figure][1] += int(t.verified)
        return {f: (n, k) for f, (n, k) in out.items()}

    def summary(self) -> dict[str, Any]:
        """``--json``'s last line."""
        n = len(self.trials)
        k = sum(t.verified for t in self.trials)
        lo, hi = wilson(k, n)
        return {"n": n, "verified": k, "rate": round(k / n, 4) if n else None,
                "interval": [round(lo, 4), round(hi, 4)], "failures": self.failures(),
                "figures": {f: {"runs": r, "verified": v} for f, (r, v) in self.by_figure().items()},
                "seeds": [self.trials[0].seed, self.trials[-1].seed] if n else None, "cell": self.cell,
                "thesis": {"runs": THESIS_RUNS, "verified": THESIS_VERIFIED, "plans": THESIS_PLANS}}


def schedule(figures: Sequence[str], n: int, first_seed: int) -> list[tuple[int, str, int]]:
    """(index, figure, seed) of each trial: figure i mod P, seed first + i."""
    return [(i, figures[i % len(figures)], first_seed + i) for i in range(n)]


def run(plans: Mapping[str, tuple[str, str]], n: int, first_seed: int, run_series: RunSeries,
        done: Mapping[int, Trial] | None = None, on_trial: Callable[[Trial], None] | None = None) -> Report:
    """Run *n* trials over *plans* (figure -> (plan path, shape path), in the order to use them).

    The assemblies are handed to *run_series* in index order, the figures in
    turn, so an experiment stopped early has done about its first assemblies
    (``-n K`` with the same database then reports those).  *done* holds trials
    already stored (by index), which are not run again; *on_trial* is called
    with each new trial as soon as it finishes.
    """
    figures = tuple(plans)
    if not figures:
        raise ValueError("no figures to assemble")
    trials: dict[int, Trial] = dict(done or {})
    todo = [(i, fig, seed) for i, fig, seed in schedule(figures, n, first_seed) if i not in trials]
    which = {seed: (i, fig) for i, fig, seed in todo}

    def finished(seed: int, result: dict) -> None:
        i, fig = which[seed]
        t = trial_from_result(i, fig, seed, result)
        trials[i] = t
        if on_trial is not None:
            on_trial(t)

    if todo:
        run_series([(seed, plans[fig][0]) for _, fig, seed in todo], finished)
    missing = [seed for i, _, seed in todo if i not in trials]
    if missing:
        raise ValueError(f"no result for seeds {missing}")
    return Report(tuple(trials[i] for i in range(n)), figures)


def plan_figures(figures: Iterable[str], shape_path: Callable[[str], str], cell_path: str, out_dir: Path,
                 ) -> dict[str, tuple[str, str]]:
    """Plan each figure with ``--acquire reach`` into *out_dir*; figure -> (plan path, shape path).

    Raises ValueError naming a figure the planner cannot build.
    """
    from somass.planner.cellfile import load_planner_cell
    from somass.planner.emit import emit
    from somass.planner.plan import plan_figure
    from somass.planner.shape import load_shape

    cell = load_planner_cell(cell_path)
    out: dict[str, tuple[str, str]] = {}
    for fig in figures:
        shape = shape_path(fig)
        res = plan_figure(load_shape(shape), cell)
        if res.plan is None:
            raise ValueError(f"{fig}: no buildable plan ({res.explain()})")
        path = out_dir / f"{fig}-reach.txt"
        path.write_text(emit(res.plan, acquire="reach", source=shape), encoding="utf-8")
        out[fig] = (str(path), shape)
    return out


def command(n: int, first_seed: int, cell_path: str, shapes: Mapping[str, str], trial: Callable[[dict, int], dict],
            workers: int, db: str | None, echo: Callable[[str], None]) -> Report:
    """``somass experiment vision-assembly``: plan *shapes* (figure -> shape path), run *n* assemblies.

    *trial* is ``somass.cli.trial_run`` (one run's JSON summary; module-level, so a pool worker gets it by
    reference).  With *db*, each assembly is stored as it finishes and a second run resumes.
    """
    import functools
    import shutil
    import tempfile

    from somass.trials import engine

    tmp = Path(tempfile.mkdtemp(prefix="somass-vision-"))
    try:
        try:
            plans = plan_figures(shapes, shapes.__getitem__, cell_path, tmp)
        except ValueError as exc:
            raise CommandError(f"error: {exc}", 1) from None
        params = {"figures": list(plans), "seed": first_seed, "disturbance": list(DISTURBANCE)}
        with stored(db, "vision-assembly", params, cell_path) as store:
            done = {i: Trial(**d) for i, d in store.trials(n).items()}

            def run_series(runs: Sequence[tuple[int, str]], on_result: Callable[[int, dict], None]) -> None:
                # scored by each plan's somass-target header: every part in its own cells (less its pads), which
                # is stricter than --shape's "the parts fill the figure"
                spec = {"by_seed": {str(seed): {"plan": plan, "cell": cell_path, "disturbance": list(DISTURBANCE)}
                                    for seed, plan in runs}}
                engine.run(spec, [seed for seed, _ in runs], functools.partial(seed_trial, trial), on_result,
                           workers=workers)

            def on_trial(t: Trial) -> None:
                store.add(t.index, t.verified, t.as_dict())
                echo(f"{t.figure} seed {t.seed}: " + ("verified" if t.verified else f"{t.module}: {t.message}"))

            try:
                report = run(plans, n, first_seed, run_series, done=done, on_trial=on_trial)
                return Report(report.trials, report.figures, Path(cell_path).stem)
            except (engine.TrialCrash, engine.EngineError) as exc:
                raise CommandError(f"error: {exc}", 1) from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def table(report: Report) -> str:
    """The count per figure and in all, beside the thesis's 12 of 12, and the failures."""
    s = report.summary()
    where = f" on the {report.cell} cell" if report.cell else ""
    lines = [f"vision-guided assembly (§4.7){where}: parts disturbed ±30 mm, ±15°; every part acquired by reach", ""]
    lines.append(f"{'figure':<10} {'runs':>5} {'verified':>9}")
    for fig, (r, v) in report.by_figure().items():
        lines.append(f"{fig:<10} {r:>5} {v:>9}")
    lo, hi = s["interval"]
    rate = f"{100 * s['rate']:.1f} %" if s["rate"] is not None else "-"
    lines.append(f"{'all':<10} {s['n']:>5} {s['verified']:>9}   {rate}, 95 % interval "
                 f"{100 * lo:.1f}-{100 * hi:.1f} %  (seeds {s['seeds'][0]}-{s['seeds'][1]})" if s["n"] else "")
    tlo, thi = wilson(THESIS_VERIFIED, THESIS_RUNS)
    lines.append(f"{'thesis':<10} {THESIS_RUNS:>5} {THESIS_VERIFIED:>9}   100.0 %, 95 % interval "
                 f"{100 * tlo:.1f}-{100 * thi:.1f} %  ({THESIS_PLANS} plans, 2 runs each)")
    lines.append("")
    if s["failures"]:
        lines.append("failures (module: assumption, count, seeds):")
        for g in s["failures"]:
            lines.append(f"  {g['module']}: {g['assumption']}  {g['count']}  seeds {g['seeds']}")
    else:
        lines.append("failures: none")
    return "\n".join(lines)
