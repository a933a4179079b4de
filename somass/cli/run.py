"""``somass run``: one run of a plan on a simulated cell, and the session opener the run pipeline is handed.

``open_session`` builds the simulated cell (the composition root's one
builder, docs/execution.md); the option parsers of ``--disturbance`` and
``--fault`` are shared with ``somass trials``.
"""
from __future__ import annotations

import sys

import click

from somass.cli.common import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK


def open_session(cell: str | None, seed: int, header: dict | None, shape_cells, frames: str | None,
                 video: str | None, fps: float, disturbance: tuple[float, float] | None = None,
                 faults=None):
    """Build the simulated cell for one run: the :class:`somass.run.session.OpenSession` of the pipeline.

    A module-level function, so that a process pool can pickle it by
    reference (``somass.run.run_trial``).  *faults*, when not None, is
    passed on to the simulator's session as ``faults=``.
    """
    from sim.session import open_session as open_sim_session

    extra = {} if faults is None else {"faults": faults}
    return open_sim_session(cell, seed, header, shape_cells, frames, video, fps, disturbance=disturbance, **extra)


def _disturbance_option(value: str | None) -> tuple[float, float] | None:
    """``--disturbance XY,YAW``: two finite numbers >= 0 (mm, degrees), in the range a cell honours."""
    if value is None:
        return None
    from somass.run import RunError
    from somass.run.options import check_disturbance

    try:
        xy, yaw = (float(v) for v in value.split(","))
    except ValueError:
        raise click.BadParameter(f"{value!r}: write XY,YAW (mm, degrees), e.g. 30,40") from None
    try:
        return check_disturbance(xy, yaw)
    except RunError as exc:
        raise click.BadParameter(f"{value!r}: {str(exc).split('error: ', 1)[-1]}") from None


def _faults_option(ctx, param, value):
    from sim.faults import FaultError, parse

    try:
        return tuple(parse(v).text for v in value)
    except FaultError as exc:
        raise click.BadParameter(str(exc).split("error: ", 1)[-1]) from None


@click.command("run")
@click.argument("plan")
@click.option("--cell", "cell", default=None,
              help="The cell file or bundled cell name (default: the one a bundled plan names, else the default cell).")
@click.option("--seed", type=int, default=0, show_default=True, help="The run's seed (disturbances, errors, noise).")
@click.option("--shape", "shape", default=None,
              help="Score against this figure (a .shape file, or a bundled figure's name such as chair) "
                   "instead of the plan's somass-target header (a bundled plan without one knows its figure).")
@click.option("--json", "as_json", is_flag=True, help="Make the last line of stdout a JSON summary.")
@click.option("--trace", "trace", type=click.Path(dir_okay=False), default=None,
              help="Write one JSONL record per module call.")
@click.option("--frames", "frames", type=click.Path(file_okay=False), default=None,
              help="Save the overview camera's frames (PNG) into this directory.")
@click.option("--video", "video", type=click.Path(dir_okay=False), default=None,
              help="Save the overview camera's frames as an MP4 video.")
@click.option("--fps", type=float, default=5.0, show_default=True, help="Frames per simulated second for --frames/--video.")
@click.option("--yaw", "yaw", type=click.Choice(["auto", "right", "vplus"]), default="auto", show_default=True,
              help="How RZ turns the hand: right-handed (somass planner plans) or V+ (thesis plans); "
                   "auto: right-handed when the plan has a somass-target header.")
@click.option("--disturbance", "disturbance", callback=lambda c, p, v: _disturbance_option(v), default=None,
              metavar="XY,YAW", help="Disturb every part by up to ± XY mm and ± YAW degrees (e.g. 30,40), "
                                     "overriding the cell's [disturbance].")
@click.option("--fault", "faults", multiple=True, callback=_faults_option, metavar="SPEC",
              help="Inject a fault (repeatable; as somass trials --fault).")
@click.option("--report", "report", type=click.Path(dir_okay=False), default=None,
              help="Write a self-contained HTML report: verdict, parts, module-call timeline, keyframes.")
def run_cmd(plan: str, cell: str | None, seed: int, shape: str | None, as_json: bool, trace: str | None,
            frames: str | None, video: str | None, fps: float, yaw: str,
            disturbance: tuple[float, float] | None, faults: tuple[str, ...] = (), report: str | None = None) -> None:
    """Check a plan, build the cell from the seed, run the plan and score the assembly (thesis §4.1.3, §7.2).

    Exit 0 for a verified assembly (or a plan without a target that ran
    without error), 1 when the assembly failed or a module failed, 2 on bad input.
    """
    from somass.run import RunError, prepare, run_prepared
    from somass.run.progress import BoundedLines
    from somass.run.text import result_lines

    progress = BoundedLines(click.echo)
    opener, html = open_session, _RunReport.make(report, progress, trace) if report else None
    if html is not None:
        opener, progress, trace = html.open_session, html, html.trace
    try:
        prepared = prepare(plan, cell=cell, seed=seed, shape=shape, trace=trace, frames=frames, video=video,
                           fps=fps, yaw=yaw, disturbance=disturbance)
        rep = run_prepared(prepared, opener, progress, faults=faults or None)
    except RunError as exc:
        if html is not None:
            html.cleanup()
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    if html is not None:
        html.write(rep.to_json())
    for row in progress.finish() + result_lines(rep):
        click.echo(row)
    if as_json:
        import json

        click.echo(json.dumps(rep.to_json(), sort_keys=True))
    raise SystemExit(EXIT_OK if rep.ok else EXIT_FAILED)


class _RunReport:
    """``somass run --report``: a keyframe at each plan line and the trace, written as one HTML page at the end.

    It wraps the run's session opener (to attach the observers of
    :mod:`sim.keyframes`, which do not disturb the run) and its progress
    callback (to take the pictures at each line); the trace goes to the
    user's ``--trace`` file, or a temporary one.
    """

    def __init__(self, path: str, inner, trace: str | None):
        import tempfile

        self.path, self.inner, self.log = path, inner, None
        self._tmp = None if trace else tempfile.mkdtemp(prefix="somass-report-")
        self.trace = trace or f"{self._tmp}/trace.jsonl"

    @staticmethod
    def make(path: str, inner, trace: str | None) -> "_RunReport":
        from somass.atomic import OutputError, check_parent

        try:
            check_parent(path)
        except OutputError as exc:
            click.echo(str(exc), err=True)
            raise SystemExit(EXIT_BAD_INPUT)
        return _RunReport(path, inner, trace)

    def open_session(self, *args, **kwargs):
        from sim.keyframes import Keyframes
        from somass.trials.run_report import KeyframeLog

        session = open_session(*args, **kwargs)
        self.log = KeyframeLog(Keyframes(session.cell).take)
        return session

    def started(self, prepared) -> None:
        self.inner.started(prepared)
        self.log.capture(None, None, "start")

    def line(self, record) -> None:
        self.inner.line(record)
        self.log.capture(record.line, record.sim_time_s, record.text)

    def finish(self) -> list[str]:
        return self.inner.finish()

    def write(self, rep: dict) -> None:
        import json
        import shlex

        from somass.atomic import OutputError
        from somass.trials.run_report import write_run_report

        records = []
        try:
            with open(self.trace, encoding="utf-8") as fh:
                records = [json.loads(line) for line in fh if line.strip()]
        except FileNotFoundError:
            pass
        if self.log is not None:   # the state the run ended in (the line callbacks come before each line)
            self.log.capture(None, rep.get("sim_time_s"), "end of the run")
        command = "somass " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        try:
            write_run_report(self.path, rep, records, self.log.frames if self.log else [], command)
        except OutputError as exc:
            click.echo(str(exc), err=True)
            raise SystemExit(EXIT_BAD_INPUT)
        finally:
            self.cleanup()
        click.echo(f"wrote {self.path}")

    def cleanup(self) -> None:
        """Remove the temporary trace (the user's own --trace file stays)."""
        import shutil

        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
