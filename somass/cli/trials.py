"""``somass trials`` and ``somass trials report``: a plan on many seeds, stored and explained (thesis §4.1.4, §4.7).

``trial_run`` is module-level so that a process pool pickles it by reference.
"""
from __future__ import annotations

import click

from somass.cli.common import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK
from somass.cli.run import _disturbance_option, _faults_option, open_session


def trial_run(spec: dict, seed: int) -> dict:
    """One trial of ``somass trials``: the run's JSON summary for *seed* (module-level: pickled by reference)."""
    from somass.trials.runner import run_one

    return run_one(spec, seed, open_session)


class _TrialsGroup(click.Group):
    """``somass trials PLAN …`` runs trials; ``somass trials report DB`` reads them (a plan named
    ``report`` is written ``./report``)."""

    def parse_args(self, ctx, args):
        if args and args[0] not in self.commands and args[0] not in ("-h", "--help"):
            args = ["run", *args]
        return super().parse_args(ctx, args)


@click.group("trials", cls=_TrialsGroup)
def trials_group() -> None:
    """Run a plan on many seeds, store every trial, and count and explain the failures (thesis §4.1.4, §4.7).

    \b
    somass trials PLAN [--seeds A:B] [--workers N] [--db FILE] [--dask local|ADDRESS] [--fault SPEC]… [--json]
    somass trials report DB [--html FILE] [--json]
    """


def _seeds_option(ctx, param, value):
    from somass.trials.spec import parse_seeds

    try:
        return parse_seeds(value)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None


@trials_group.command("run")
@click.argument("plan")
@click.option("--cell", "cell", default=None, help="The cell file or bundled cell name (default: the default cell).")
@click.option("--shape", "shape", default=None, help="Score against this figure instead of the plan's target header.")
@click.option("--seeds", "seeds", default="0:100", show_default=True, callback=_seeds_option, metavar="A:B",
              help="Seeds A to B-1 (one trial each).")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Worker processes (default: the machine's cores); 1 runs the trials in this process.")
@click.option("--db", "db", type=click.Path(dir_okay=False), default="trials.sqlite", show_default=True,
              help="The results database (SQLite); a second run with the same arguments resumes.")
@click.option("--dask", "dask", default=None, metavar="local|ADDRESS",
              help="Run on Dask: 'local' starts a LocalCluster, else the address of a scheduler (tcp://host:8786).")
@click.option("--disturbance", "disturbance", callback=lambda c, p, v: _disturbance_option(v), default=None,
              metavar="XY,YAW", help="Disturb every part by up to ± XY mm and ± YAW degrees.")
@click.option("--fault", "faults", multiple=True, callback=_faults_option, metavar="SPEC",
              help="Inject a fault (repeatable): camera-bump:DEG,MM[@T], lighting:F, backlash:F, "
                   "part-shift:ID,MM, grip-slip:P.")
@click.option("--yaw", "yaw", type=click.Choice(["auto", "right", "vplus"]), default="auto", show_default=True,
              help="How RZ turns the hand (as somass run).")
@click.option("--json", "as_json", is_flag=True, help="Make the last line of stdout the JSON summary.")
def trials_run_cmd(plan: str, cell: str | None, shape: str | None, seeds: range, workers: int | None, db: str,
                   dask: str | None, disturbance, faults: tuple[str, ...], yaw: str, as_json: bool) -> None:
    """Run PLAN once per seed (each trial is `somass run PLAN --seed K`), store each result as it finishes,
    and summarise: verified k of n with a 95 % Wilson interval, times, and the failures by module and assumption.

    Exit 0 when every trial ran (whatever it verified), 1 when a trial crashed or the engine failed,
    2 on bad input.
    """
    import json
    import os

    from somass.trials import engine, summary
    from somass.trials.db import DatabaseError, ResultsDB
    from somass.trials.outcome import outcome
    from somass.trials.progress import Progress
    from somass.trials.spec import SpecError, TrialSpec

    if dask is not None and (msg := engine.dask_missing_message()):
        click.echo(f"error: {msg}", err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    try:
        spec = TrialSpec.make(plan, cell=cell, shape=shape, disturbance=disturbance, faults=faults, yaw=yaw)
        store = ResultsDB(db)
    except (ValueError, SpecError, DatabaseError) as exc:   # the run's RunError is a ValueError
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    where = os.path.abspath(db)
    with store:
        store.add_series(spec)
        stored = store.stored_seeds(spec) & set(seeds)
        todo = [s for s in seeds if s not in stored]
        n = workers or engine.default_workers()
        how = f"dask {dask}" if dask else ("this process" if n == 1 else f"{n} worker processes")
        click.echo(f"trials of {plan}: seeds {seeds.start}:{seeds.stop} ({len(seeds)}), {len(stored)} stored, "
                   f"{len(todo)} to run on {how}; faults: {', '.join(faults) or 'none'}; db: {where}")
        bar = Progress(len(todo))

        def on_result(seed: int, result: dict) -> None:
            store.add(spec, seed, result)
            bar.add(outcome(result).verified)

        code = EXIT_OK
        try:
            if todo:
                engine.run(spec.as_dict(), todo, trial_run, on_result, workers=workers, dask=dask,
                           warn=lambda msg: click.echo(f"\nwarning: {msg}", err=True))
        except ValueError as exc:            # bad input the run found (a plan that fails its check …)
            bar.close()
            click.echo(str(exc), err=True)
            raise SystemExit(EXIT_BAD_INPUT)
        except (engine.TrialCrash, engine.EngineError) as exc:
            bar.close()
            click.echo(f"error: {exc}", err=True)
            if isinstance(exc, engine.TrialCrash):
                click.echo(f"reproduce: {spec.run_command(exc.seed)}", err=True)
            code = EXIT_FAILED
        except KeyboardInterrupt:
            bar.close()
            click.echo(f"interrupted: {bar.done} trials stored this time; run the same command again to resume",
                       err=True)
            raise SystemExit(130)
        bar.close()
        rows = store.rows(spec.key, seeds)
    s = summary.summarise(rows, db=where, elapsed=bar.elapsed if len(stored) == 0 and todo else None)
    click.echo(summary.text(s, {r.seed: spec.run_command(r.seed) for r in rows if not r.verified}))
    click.echo(f"db: {where}")
    if as_json:
        click.echo(json.dumps(s, sort_keys=True))
    raise SystemExit(code)


@trials_group.command("report")
@click.argument("db", type=click.Path(dir_okay=False))
@click.option("--html", "html", type=click.Path(dir_okay=False), default=None,
              help="Write a self-contained HTML report (plots embedded; no network).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON summary per series, one a line.")
def trials_report_cmd(db: str, html: str | None, as_json: bool) -> None:
    """Summarise every series of trials stored in DB (and write them as one HTML page with --html)."""
    import json
    import os

    from somass.trials import summary
    from somass.trials.db import DatabaseError, ResultsDB

    if not os.path.isfile(db):
        click.echo(f"{db}: error: no such results database", err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    try:
        store = ResultsDB(db)
    except DatabaseError as exc:
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    with store:
        series = store.series()
        groups = [(s, store.rows(s["key"])) for s in series]
    groups = [(s, rows) for s, rows in groups if rows]
    if not groups:
        click.echo(f"{db}: no trials stored")
    for s, rows in groups:
        summ = summary.summarise(rows, db=os.path.abspath(db))
        if as_json:
            click.echo(json.dumps({"series": s, **summ}, sort_keys=True))
            continue
        from somass.trials.report_html import series_title

        click.echo(series_title(s))
        click.echo(summary.text(summ))
        click.echo("")
    if html:
        from somass.atomic import OutputError
        from somass.trials.report_html import write_trials_report

        try:
            write_trials_report(html, groups, db)
        except OutputError as exc:
            click.echo(str(exc), err=True)
            raise SystemExit(EXIT_BAD_INPUT)
        click.echo(f"wrote {html}")
