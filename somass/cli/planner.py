"""``somass solve``, ``somass show`` and ``somass plan``: the planner's commands (thesis §4.1.2)."""
from __future__ import annotations

import click

from somass.cli.common import EXIT_BAD_INPUT, EXIT_FAILED, _data_path, _fail_output


def _load_shape_or_exit(name: str):
    """Parse a .shape file or bundled figure; a bad one prints FILE:LINE: error and exits 2."""
    from somass.planner.shape import ShapeError, load_shape

    path = _data_path("shape", name)
    try:
        return load_shape(path)
    except ShapeError as exc:
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)


@click.command("solve")
@click.argument("shape")
@click.option("--count", "count_only", is_flag=True, help="Print only the counts.")
@click.option("--limit", type=click.IntRange(min=1), default=None, help="Stop after N unique solutions.")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
def solve_cmd(shape: str, count_only: bool, limit: int | None, as_json: bool) -> None:
    """Find how the seven Soma-4 parts fill SHAPE, a .shape file or a bundled figure (labelled and unique
    counts, §4.1.2)."""
    import json

    from somass.planner.listing import LEGEND, layers_text, solve

    fig = _load_shape_or_exit(shape)
    res = solve(fig, limit=limit)
    if as_json:
        click.echo(json.dumps(res.as_dict(with_solutions=not count_only)))
    else:
        more = "" if res.complete else f" (stopped at --limit {limit})"
        if not count_only:
            click.echo(f"; {LEGEND}")
            for k, sol in enumerate(res.unique, start=1):
                click.echo(f"solution {k}:")
                click.echo(layers_text(fig, sol))
        click.echo(f"{fig.name}: {len(res.unique)} unique, {res.labelled} labelled solutions{more} "
                   f"(symmetry group of order {res.group_order})")
    if not res.unique:
        if not as_json:
            click.echo(f"{fig.name}: no solution (search exhausted)", err=True)
        raise SystemExit(EXIT_FAILED)


@click.command("show")
@click.argument("shape")
@click.option("--solution", "k", type=click.IntRange(min=0), default=0,
              help="Draw unique solution K (1-based); 0 draws the bare figure.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), required=True, help="The PNG to write.")
def show_cmd(shape: str, k: int, output: str) -> None:
    """Draw SHAPE, or one of its covers coloured by piece, as an isometric PNG."""
    from somass.atomic import OutputError, atomic_path, check_parent
    from somass.planner.picture import draw
    from somass.planner.solver import Cover

    fig = _load_shape_or_exit(shape)
    try:
        check_parent(output)
    except OutputError as exc:
        _fail_output(exc)
    sol = None
    if k:
        cover = Cover(fig)
        masks = cover.unique(limit=k)
        if len(masks) < k:
            click.echo(f"{shape}: error: --solution {k}, but the figure has only {len(masks)} unique solutions",
                       err=True)
            raise SystemExit(EXIT_BAD_INPUT if masks else EXIT_FAILED)
        sol = cover.solution(masks[k - 1])
    title = f"{fig.name}" + (f" — solution {k}" if k else "")
    try:
        with atomic_path(output) as tmp:
            draw(fig, sol, tmp, title=title)
    except OutputError as exc:
        _fail_output(exc)
    except OSError as exc:
        click.echo(f"{output}: error: cannot write: {exc.strerror}", err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    click.echo(f"wrote {output}")


@click.command("plan")
@click.argument("shape")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Write the plan here (default: print it).")
@click.option("--acquire", type=click.Choice(["zpatget", "reach"]), default="zpatget", show_default=True,
              help="How parts are acquired: SOMASS's sweeps, or the vision module reach (§4.8).")
@click.option("--solution", "k", type=click.IntRange(min=1), default=None,
              help="Plan only unique cover K (as 'somass solve' lists them) and its symmetric images.")
@click.option("--cell", "cell_path", default=None,
              help="The cell file or bundled cell name with the parts' presentations (default: the default cell).")
@click.option("--strict-clearance", is_flag=True, default=False,
              help="No finger beside a placed cube at the put-down (no finger gaps; declines the Soma cube).")
@click.option("--pat", is_flag=True, default=False,
              help="Pat the finished figure together (zpat, §4.1.2) and score it unpadded.")
def plan_cmd(shape: str, output: str | None, acquire: str, k: int | None, cell_path: str | None,
             strict_clearance: bool, pat: bool) -> None:
    """Plan the assembly of SHAPE: cover, stable order, grasps, regrasps, padding (§4.1.2); write the plan."""
    from somass.atomic import OutputError, check_parent, write_text
    from somass.planner.cellfile import CellFileError, load_planner_cell
    from somass.planner.emit import emit
    from somass.planner.plan import plan_figure

    fig = _load_shape_or_exit(shape)
    if output is not None:
        try:
            check_parent(output)
        except OutputError as exc:
            _fail_output(exc)
    try:
        cell = load_planner_cell(_data_path("cell", cell_path))
    except CellFileError as exc:
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    res = plan_figure(fig, cell, solution=k, strict=strict_clearance)
    if res.plan is None:
        if k is not None and res.covers_tried == 0:
            click.echo(f"{shape}: error: --solution {k}, but the figure has fewer unique solutions", err=True)
            raise SystemExit(EXIT_BAD_INPUT)
        click.echo(f"{shape}: no buildable plan for {fig.name}: {res.explain()}", err=True)
        raise SystemExit(EXIT_FAILED)
    text = emit(res.plan, acquire=acquire, source=shape, pat=pat)
    if output is None:
        click.echo(text, nl=False)
        return
    try:  # never a half-written plan
        write_text(output, text)
    except OutputError as exc:
        _fail_output(exc)
    click.echo(f"wrote {output}: {fig.name}, {len(res.plan.steps)} parts, "
               f"{sum(len(s.route.regrasps) for s in res.plan.steps)} regrasps, "
               f"{res.plan.finger_gaps} finger gap(s) ({res.explain()})")
