"""The ``somass`` command line: click commands only (DESIGN §3, §10).

This is the composition root: the one file under ``somass/`` allowed to
import ``sim`` and build a simulated cell.  Commands parse their options and
call library functions; the work lives elsewhere.

Exit codes: 0 ok, 1 the job failed (problems found, assembly not verified),
2 bad input or usage.
"""
from __future__ import annotations

import click

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="somass")
def cli() -> None:
    """somass: task-level assembly programming with behavioural modules, in a simulated cell."""


# Each issue adds its commands below, in its own section, and keeps them thin.

# --- language: check, modules (issue 2) -------------------------------------

# --- planner: solve, plan, show (issue 3) -----------------------------------

# --- cell: render (issue 4) --------------------------------------------------

# --- execution: run (issue 5) -----------------------------------------------

# --- vision (issue 6) --------------------------------------------------------

# --- experiments (issue 7) ---------------------------------------------------


def main() -> None:
    cli()
