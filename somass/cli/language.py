"""``somass check`` and ``somass modules``: the plan language's static check and the module catalogue (thesis §7.2, appendix A)."""
from __future__ import annotations

import click

from somass.cli.common import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK, _data_path


@click.command("check")
@click.argument("paths", nargs=-1, type=click.Path())
@click.option("--cell", "cell", default=None,
              help="Cell file or bundled cell name whose names seed the symbol table (default: a bundled plan's "
                   "own cell, from the index, else the default cell).")
@click.option("--json", "as_json", is_flag=True, help="Print the diagnostics as JSON.")
@click.option("-q", "--quiet", is_flag=True, help="Print only problems.")
@click.option("--strict", is_flag=True, help="Make warnings (a call whose assumed world nothing establishes) errors.")
def check_cmd(paths: tuple[str, ...], cell: str | None, as_json: bool, quiet: bool, strict: bool) -> None:
    """Statically check plans before anything moves (the bundled plans when no PATH is given).

    Also walks each clean plan with the world its calls assume (thesis §7.2): a call whose
    precondition nothing before it establishes is a warning.  Exit 0 when no plan has an
    error (warnings alone leave it 0, unless --strict), 1 when problems were found, 2 on bad usage.
    """
    import dataclasses
    import json

    from somass.lang.cellnames import load_cell_names
    from somass.lang.check import check_file
    from somass.lang.errors import PlanError
    from somass.lang.locate import collect_plans
    from somass.registry import FamilyImportError, default_registry

    try:
        names = load_cell_names(_data_path("cell", cell))
    except PlanError as e:
        click.echo(str(e), err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    files, missing = collect_plans(paths)
    for m in missing:
        click.echo(m, err=True)
    if missing:
        raise SystemExit(EXIT_BAD_INPUT)
    if not files:
        click.echo("error: no plans to check", err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    try:
        registry = default_registry()
    except FamilyImportError as exc:    # a module family that fails to import is named, not a traceback
        click.echo(f"error: {exc}", err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    report, problems = [], 0
    from pathlib import Path

    from somass.data import plan_entry
    own: dict[str, object] = {}
    for f in files:
        plan_cell = plan_entry(Path(f)).cell if cell is None else None   # a bundled plan's own cell (the index)
        if plan_cell is not None and plan_cell not in own:
            try:
                own[plan_cell] = load_cell_names(_data_path("cell", plan_cell))
            except PlanError as e:
                click.echo(str(e), err=True)
                raise SystemExit(EXIT_BAD_INPUT)
        diags = check_file(f, registry, own[plan_cell] if plan_cell is not None else names, world=True)
        if strict:
            diags = [dataclasses.replace(d, severity="error") for d in diags]
        problems += sum(1 for d in diags if d.severity == "error")
        report.append({"path": str(f), "diagnostics": [d.as_dict() for d in diags]})
        if as_json:
            continue
        for d in diags:
            click.echo(d.format())
        if not diags and not quiet:
            click.echo(f"{f}: ok")
    if as_json:
        click.echo(json.dumps({"plans": report, "problems": problems}, indent=2))
    elif not quiet or problems:
        bad = sum(1 for r in report if any(d["severity"] == "error" for d in r["diagnostics"]))
        warned = sum(1 for r in report for d in r["diagnostics"] if d["severity"] != "error")
        click.echo(f"{len(files)} plan(s) checked: {bad} with problems, {problems} problem(s) in all"
                   + (f", {warned} warning(s)" if warned else ""))
    raise SystemExit(EXIT_FAILED if problems else EXIT_OK)


@click.command("modules")
@click.option("--json", "as_json", is_flag=True, help="The catalogue as JSON data.")
@click.option("--markdown", "as_markdown", is_flag=True, help="The catalogue as Markdown (docs/modules.md).")
def modules_cmd(as_json: bool, as_markdown: bool) -> None:
    """Print the catalogue of behavioural modules and their specifications (thesis appendix A)."""
    from somass.lang import catalogue
    from somass.registry import FamilyImportError, default_registry

    if as_json and as_markdown:
        click.echo("error: choose one of --json and --markdown", err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    try:
        reg = default_registry()
    except FamilyImportError as exc:
        click.echo(f"error: {exc}", err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    if as_json:
        click.echo(catalogue.as_json(reg))
    elif as_markdown:
        click.echo(catalogue.markdown(reg), nl=False)
    else:
        click.echo(catalogue.text(reg), nl=False)
