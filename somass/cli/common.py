"""What the commands share: the exit codes, and naming a plan, shape or cell on the command line.

Exit codes: 0 ok, 1 the job failed (problems found, assembly not verified),
2 bad input or usage (docs/architecture.md §10).
"""
from __future__ import annotations

import click

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


def _data_path(kind: str, name: str | None) -> str:
    """A plan, shape or cell named on the command line: a file, else a bundled item (``somass.data``).

    A cell may be omitted (None: the default cell).  A name that is neither
    a file nor bundled prints a did-you-mean and exits 2.
    """
    from somass.data import DataError, cell_or_default, resolve

    try:
        path = str(cell_or_default(name) if kind == "cell" else resolve(kind, name))
    except DataError as exc:
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    if kind == "cell":
        _check_whole_cell(path)
    return path


def _check_whole_cell(path: str) -> None:
    """Refuse a cell file whose simulator sections are wrong too, before any command uses it (exit 2).

    The software reads only the nominal cell; the composition root also has
    the simulator read its sections, so ``check`` and ``plan`` refuse what
    ``run`` would, with the same located message.
    """
    from sim.cellfile import CellError, load

    try:
        load(path)
    except CellError as exc:
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)


def _fail_output(exc: OSError) -> None:
    """An output that cannot be written: its message (``PATH: error: …``), exit 2."""
    click.echo(str(exc), err=True)
    raise SystemExit(EXIT_BAD_INPUT)
