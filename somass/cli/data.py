"""``somass data`` and ``somass data show``: the bundled plans, shapes and cells (``somass.data``)."""
from __future__ import annotations

import click

from somass.cli.common import EXIT_BAD_INPUT


@click.group("data", invoke_without_command=True)
@click.option("--json", "as_json", is_flag=True, help="The list as JSON: kind, name and path of each item.")
@click.pass_context
def data_group(ctx: click.Context, as_json: bool) -> None:
    """List the bundled plans, shapes and cells, with where they are installed.

    Any command that takes a plan, a shape or a cell takes one of these names
    (``chair``, ``plan56.txt``, ``reach``); a path to an existing file wins.
    """
    if ctx.invoked_subcommand is not None:
        return
    import json

    from somass.data import DataError, all_items, bundled_root

    try:
        listed = all_items()
        root = bundled_root()
    except DataError as exc:
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    if as_json:
        click.echo(json.dumps({"root": str(root), "items": [i.as_dict() for i in listed]}, indent=2))
        return
    click.echo(f"bundled data: {root}")
    width = max(len(i.name) for i in listed)
    for i in listed:
        what = ""
        if i.entry is not None and (i.entry.shape or i.entry.cell):
            built = f"builds {i.entry.shape}" if i.entry.shape else "scored by its somass-target header"
            what = f"  ({built} on the {i.entry.cell or 'default'} cell)"
        click.echo(f"{i.kind:5} {i.name:{width}}  {i.path}{what}")


@data_group.command("show")
@click.argument("name")
def data_show_cmd(name: str) -> None:
    """Print the bundled plan, shape or cell NAME (a plan first: ``chair.shape`` for the figure)."""
    from somass.data import DataError, show

    try:
        _, text = show(name)
    except DataError as exc:
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    click.echo(text, nl=False)
