"""``somass experiment``: the thesis's measurements of behavioural modules (thesis §4.7, §5.5).

The trial factories build each trial's simulated cell here, in the
composition root; ``reach_trial`` is module-level so that a process pool
gets it by reference.
"""
from __future__ import annotations

import sys

import click

from somass.cli.common import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK, _data_path, _fail_output
from somass.cli.trials import trial_run


@click.group("experiment")
def experiment_group() -> None:
    """Measure behavioural modules the way the thesis did (seeded; side by side with its figures)."""


def _reach_trials(cell: str, seed: int, max_rotation: float):
    """The trial factory of the reach accuracy test: the composition root builds each trial's cell."""
    from sim.cellfile import load
    from sim.reach_setup import trial, truth
    from somass.experiments.reach_accuracy import TrialSetup

    spec = load(cell)
    parts = sorted(spec.parts)

    def make(i: int) -> TrialSetup:
        part = parts[i % len(parts)]
        sc, pl = trial(spec, seed * 100003 + i, part, max_rotation=max_rotation)
        return TrialSetup(sc.devices, part, sc.devices.locations[f"{part}.get"], lambda: truth(sc, part),
                          {"distance": pl.distance, "pitch": pl.pitch, "yaw": pl.yaw},
                          frames=lambda: sc.devices.camera_named().grabs)
    return make


@experiment_group.command("reach-accuracy")
@click.option("-n", "n", type=click.IntRange(min=1), default=14, show_default=True,
              help="Number of trials (the thesis made 14: 7 parts on 14 places).")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the series (trial i has its own cell).")
@click.option("--max-rotation", "max_rotation", type=click.FloatRange(min=0.0, max=45.0), default=15.0,
              show_default=True, help="Parts are turned up to ± this many degrees (the thesis's test: 15).")
@click.option("--cell", "cell", default=None, help="The cell file or bundled cell name (default: the default cell).")
@click.option("--json", "as_json", is_flag=True, help="Print the trials as JSON; the last line is the summary.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="Also write the table as CSV.")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Run the trials in this many worker processes (as somass trials; default: one after another).")
@click.option("--db", "db", type=click.Path(dir_okay=False), default=None,
              help="Store each trial in this results database (as somass trials); a second run resumes.")
def reach_accuracy_cmd(n: int, seed: int, max_rotation: float, cell: str | None, as_json: bool,
                       output: str | None, workers: int | None = None, db: str | None = None) -> None:
    """The accuracy test of reach (thesis §4.7, figure 4-14): camera 540-600 mm away, pitch 25-35°, yaw -10…20°,
    parts ±30 mm from nominal; the table and the mean and sd of the errors beside the thesis's."""
    import json

    from sim.cellfile import CellError
    from somass.atomic import OutputError, check_parent, write_text
    from somass.experiments import reach_accuracy as ra

    if output is not None:
        try:
            check_parent(output)
        except OutputError as exc:
            _fail_output(exc)
    cell_path = _data_path("cell", cell)
    try:
        make = _reach_trials(cell_path, seed, max_rotation)
    except CellError as exc:
        msg = str(exc)
        click.echo(msg if "error:" in msg else f"error: {msg}", err=True)
        raise SystemExit(EXIT_BAD_INPUT)

    def progress(items):
        with click.progressbar(items, label="reach trials", file=sys.stderr) as bar:
            yield from bar

    if workers is None and db is None:
        report = ra.run(n, make, seed=seed, max_rotation=max_rotation, progress=progress)
    else:
        report = _reach_on_engine(n, cell_path, seed, max_rotation, workers, db)
    if output is not None:
        try:
            write_text(output, ra.csv_text(report))
        except OutputError as exc:
            click.echo(str(exc), err=True)
            raise SystemExit(EXIT_FAILED)
    if as_json:
        for row in ra.rows(report):
            click.echo(json.dumps(row))
        click.echo(json.dumps(report.summary()))
    else:
        click.echo(ra.table(report))
    raise SystemExit(EXIT_OK if not report.summary()["failures"] else EXIT_FAILED)



def _stereo_trials(cell: str, seed: int, lean: float | None):
    """The trial factory of the stereo stacking test: the composition root builds each trial's cell."""
    from sim.stereo_trial import trial
    from somass.experiments.stereo_stack import StackSetup

    def make(i: int) -> StackSetup:
        sc, grasps, verified, frames, sim_time, blind = trial(cell, seed + i, lean)
        return StackSetup(sc.devices, sc.locations["place"], sc.locations["view"], grasps, verified, frames,
                          sim_time, blind)
    return make


@experiment_group.command("stereo-stack")
@click.option("-n", "n", type=click.IntRange(min=1), default=10, show_default=True,
              help="Number of stacks (the thesis made 10).")
@click.option("--seed", type=int, default=1000, show_default=True,
              help="The first stack's seed; stack i has seed SEED+i (1000 on: seeds nobody tuned on).")
@click.option("--cell", "cell", default="stereo", show_default=True, help="The cell file or bundled cell name.")
@click.option("--blind", is_flag=True, help="Also send the RTX to each block by its own kinematics (§5.6).")
@click.option("--lean", type=click.FloatRange(min=0.0, max=30.0), default=None,
              help="Fix the lean of the RTX's vertical axis (degrees; default: drawn per seed, 0-5).")
@click.option("--json", "as_json", is_flag=True, help="Print the stacks as JSON; the last line is the summary.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="Also write the table as CSV.")
def stereo_stack_cmd(n: int, seed: int, cell: str, blind: bool, lean: float | None, as_json: bool,
                     output: str | None) -> None:
    """The stacking test of chapter 5 (thesis §5.5): grasp error and yaw from the truth at each grasp, moves per
    pick, stacks verified, the vision rate; with --blind, the RTX's kinematics alone beside it (§5.6)."""
    import json

    from somass.atomic import OutputError, check_parent, write_text
    from somass.experiments import stereo_stack as ss

    if output is not None:
        try:
            check_parent(output)
        except OutputError as exc:
            _fail_output(exc)
    make = _stereo_trials(str(_data_path("cell", cell)), seed, lean)

    def progress(items):
        with click.progressbar(items, label="stereo stacks", file=sys.stderr) as bar:
            yield from bar

    report = ss.run(n, make, seed=seed, blind=blind, progress=progress)
    if output is not None:
        try:
            write_text(output, ss.csv_text(report))
        except OutputError as exc:
            click.echo(str(exc), err=True)
            raise SystemExit(EXIT_FAILED)
    if as_json:
        for row in ss.rows(report):
            click.echo(json.dumps(row))
        click.echo(json.dumps(report.summary()))
    else:
        click.echo(ss.table(report))
    raise SystemExit(EXIT_OK if report.summary()["verified"] == n else EXIT_FAILED)


@experiment_group.command("vision-assembly")
@click.option("--plans", "n_plans", type=click.IntRange(min=1, max=8), default=6, show_default=True,
              help="How many figures: the chair, then the other bundled ones by name (the thesis ran 6 plans).")
@click.option("-n", "n", type=click.IntRange(min=1), default=12, show_default=True,
              help="Assemblies in all, the figures in turn (the thesis: 12, two of each plan).")
@click.option("--seed", type=int, default=1000, show_default=True,
              help="The first assembly's seed; assembly i has seed SEED+i (1000 on: seeds nobody tuned on).")
@click.option("--cell", "cell", default=None, help="The cell file or bundled cell name (default: the default cell).")
@click.option("--json", "as_json", is_flag=True, help="Print the assemblies as JSON; the last line is the summary.")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Run the assemblies in this many worker processes (as somass trials; default: one after another).")
@click.option("--db", "db", type=click.Path(dir_okay=False), default=None,
              help="Store each assembly in this results database (as somass trials); a second run resumes.")
def vision_assembly_cmd(n_plans: int, n: int, seed: int, cell: str | None, as_json: bool, workers: int | None,
                        db: str | None) -> None:
    """The reliability test of vision-guided assembly (thesis §4.7): planned figures, every part acquired by
    reach, parts disturbed ±30 mm / ±15°; counted with a 95 % interval and the failures, beside the thesis's 12/12."""
    from somass.experiments import vision_assembly as va

    cell_path = _data_path("cell", cell)
    shapes = {f: _data_path("shape", f) for f in va.FIGURES[:n_plans]}
    _vision_assembly(va, n_plans, n, seed, cell_path, shapes, as_json, workers, db)


def _vision_assembly(va, n_plans, n, seed, cell_path, shapes, as_json, workers, db) -> None:
    import json

    try:
        report = va.command(n, seed, cell_path, shapes, trial_run, workers or 1, db,
                            lambda msg: click.echo(msg, err=True))
    except va.CommandError as exc:
        click.echo(str(exc), err=True)
        raise SystemExit(exc.code)
    if as_json:
        for t in report.trials:
            click.echo(json.dumps(t.as_dict()))
        click.echo(json.dumps(report.summary()))
    else:
        click.echo(va.table(report))
    raise SystemExit(EXIT_OK if report.summary()["verified"] == n else EXIT_FAILED)


def reach_trial(spec: dict, index: int) -> dict:
    """Trial *index* of the reach accuracy test as JSON data (module-level: a pool worker gets it by reference)."""
    from somass.experiments import reach_accuracy as ra

    make = _reach_trials(spec["cell"], spec["seed"], spec["max_rotation"])
    return ra.trial_to_json(ra.run_trial(index, make(index)))


def _reach_on_engine(n: int, cell_path: str, seed: int, max_rotation: float, workers: int | None, db: str | None):
    """The reach accuracy test on the trials machinery: workers, and a results database that resumes."""
    import os

    from somass.experiments import reach_accuracy as ra
    from somass.trials import engine
    from somass.trials.db import DatabaseError, ResultsDB
    from somass.trials.progress import Progress
    from somass.trials.spec import content_hash, project_version

    spec = {"cell": cell_path, "seed": seed, "max_rotation": max_rotation}
    trials: dict[int, ra.Trial] = {}
    store, key = None, None
    if db is not None:
        try:
            store = ResultsDB(db)
        except DatabaseError as exc:
            click.echo(str(exc), err=True)
            raise SystemExit(EXIT_BAD_INPUT)
        params = {"seed": seed, "max_rotation": max_rotation, "cell_hash": content_hash(cell_path)}
        key = store.add_experiment("reach-accuracy", params, project_version())
        trials.update({i: ra.trial_from_json(d) for i, d in store.experiment_trials(key).items() if i < n})
    todo = [i for i in range(n) if i not in trials]
    if store is not None:
        click.echo(f"reach-accuracy: {len(trials)} of {n} trials stored, {len(todo)} to run; "
                   f"db: {os.path.abspath(db)}", err=True)
    bar = Progress(len(todo))

    def on_result(index: int, data: dict) -> None:
        if store is not None:
            store.add_experiment_trial(key, index, data["failure"] is None, data)
        trials[index] = ra.trial_from_json(data)
        bar.add(data["failure"] is None)

    try:
        engine.run(spec, todo, reach_trial, on_result, workers=workers or 1)
    except (engine.TrialCrash, engine.EngineError) as exc:
        click.echo(f"error: {exc}", err=True)
        raise SystemExit(EXIT_FAILED)
    finally:
        bar.close()
        if store is not None:
            store.close()
    return ra.Report(tuple(trials[i] for i in range(n)), seed, max_rotation)
