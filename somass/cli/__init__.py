"""The ``somass`` command line: click commands only (docs/architecture.md §3, §10).

This package is the composition root: the only part of ``somass`` allowed
to import ``sim`` and build a simulated cell.  Commands parse their options
and call library functions; the work lives elsewhere.  One file per command
group; this file gathers them into the ``somass`` group and keeps the names
others import from ``somass.cli`` (``open_session`` and the trial functions
are handed to the run pipeline and to process pools, which pickle them by
reference).

Exit codes: 0 ok, 1 the job failed (problems found, assembly not verified),
2 bad input or usage.
"""
from __future__ import annotations

import click

from somass.cli.analysis import analyse_cmd
from somass.cli.common import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK
from somass.cli.data import data_group
from somass.cli.experiments import experiment_group, reach_trial
from somass.cli.language import check_cmd, modules_cmd
from somass.cli.planner import plan_cmd, show_cmd, solve_cmd
from somass.cli.render import render_cmd
from somass.cli.run import open_session, run_cmd
from somass.cli.trials import trial_run, trials_group
from somass.cli.vision import vision_cmd

__all__ = ["EXIT_BAD_INPUT", "EXIT_FAILED", "EXIT_OK", "cli", "main", "open_session", "reach_trial", "trial_run"]


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="somass")
def cli() -> None:
    """somass: task-level assembly programming with behavioural modules, in a simulated cell."""


for _command in (check_cmd, modules_cmd, analyse_cmd, data_group, solve_cmd, show_cmd, plan_cmd, render_cmd,
                 run_cmd, vision_cmd, experiment_group, trials_group):
    cli.add_command(_command)


def main() -> None:
    cli()
