"""``somass analyse``: chapter 7's analysis of the modules and the plans (thesis chapter 7)."""
from __future__ import annotations

import click

from somass.cli.common import EXIT_BAD_INPUT, _fail_output


@click.command("analyse")
@click.argument("plans", nargs=-1, type=click.Path())
@click.option("--json", "as_json", is_flag=True, help="The analysis as JSON data.")
@click.option("--markdown", "as_markdown", is_flag=True, help="The analysis as Markdown (docs/analysis.md).")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Also draw the modules' levels (figure 7-5) to this .svg or .png.")
def analyse_cmd(plans: tuple[str, ...], as_json: bool, as_markdown: bool, output: str | None) -> None:
    """Chapter 7's analysis of the modules and PLANS (the bundled plans when none is given).

    Hierarchy and levels, classification, per-plan connections (shared parameters, dependencies
    through the world), coupling, assumption, prior-knowledge and reuse tables, sizes beside the
    thesis's, and a lint of the catalogue.  Prints Markdown unless --json is given.
    """
    import json
    from pathlib import Path

    import sim
    import somass
    from somass.analysis.markdown import markdown
    from somass.analysis.picture import FORMATS, draw
    from somass.analysis.report import analyse
    from somass.atomic import OutputError, atomic_path, check_parent
    from somass.lang.errors import PlanError
    from somass.lang.locate import collect_plans
    from somass.lang.parser import parse
    from somass.lang.source import read_plan
    from somass.registry import FamilyImportError, default_registry

    if as_json and as_markdown:
        click.echo("error: choose one of --json and --markdown", err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    if output is not None and Path(output).suffix.lstrip(".").lower() not in FORMATS:
        click.echo(f"{output}: error: the picture is written as .svg or .png", err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    files, missing = collect_plans(plans)
    for m in missing:
        click.echo(m, err=True)
    if not files and not missing:
        click.echo("error: no plans to analyse", err=True)
    if missing or not files:
        raise SystemExit(EXIT_BAD_INPUT)
    try:
        registry = default_registry()
        programs = [(parse(read_plan(f), str(f)), Path(f).stem) for f in files]
    except FamilyImportError as exc:
        click.echo(f"error: {exc}", err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    except PlanError as e:
        click.echo(str(e), err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    result = analyse(registry, programs, Path(somass.__file__).parent, Path(sim.__file__).parent)
    if output is not None:
        try:
            check_parent(output)
            with atomic_path(output) as tmp:
                draw(registry, tmp, fmt=Path(output).suffix.lstrip(".").lower())
        except OutputError as exc:
            _fail_output(exc)
    click.echo(json.dumps(result.as_dict(), indent=2) if as_json else markdown(result), nl=as_json)
