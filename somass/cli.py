"""The ``somass`` command line: click commands only (docs/architecture.md §3, §10).

This is the composition root: the one file under ``somass/`` allowed to
import ``sim`` and build a simulated cell.  Commands parse their options and
call library functions; the work lives elsewhere.

Exit codes: 0 ok, 1 the job failed (problems found, assembly not verified),
2 bad input or usage.
"""
from __future__ import annotations

import sys

import click

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="somass")
def cli() -> None:
    """somass: task-level assembly programming with behavioural modules, in a simulated cell."""


# Each issue adds its commands below, in its own section, and keeps them thin.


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

# --- language: check, modules -------------------------------------


@cli.command("check")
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


@cli.command("modules")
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


# --- analysis: analyse (thesis chapter 7) --------------------------------------


@cli.command("analyse")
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


# --- bundled data: data, data show --------------------------------------------


@cli.group("data", invoke_without_command=True)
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


# --- planner: solve, plan, show -----------------------------------


def _load_shape_or_exit(name: str):
    """Parse a .shape file or bundled figure; a bad one prints FILE:LINE: error and exits 2."""
    from somass.planner.shape import ShapeError, load_shape

    path = _data_path("shape", name)
    try:
        return load_shape(path)
    except ShapeError as exc:
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)


@cli.command("solve")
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


@cli.command("show")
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


@cli.command("plan")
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


# --- cell: render --------------------------------------------------


@cli.command("render")
@click.option("--cell", "cell", default=None, help="The cell file or bundled cell name (default: the default cell).")
@click.option("--seed", type=int, default=0, show_default=True, help="The run's seed (placement, errors, noise).")
@click.option("--camera", "camera", type=click.Choice(["camera", "left", "right"]), default="camera",
              show_default=True, help="Which module camera: the RTX's, or the stereo head's left or right.")
@click.option("--overview", is_flag=True, help="The fixed observer's view of the whole cell (no module gets it).")
@click.option("--grey", is_flag=True, help="A grey frame, as the grey visual routines see it.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), required=True, help="The PNG to write.")
def render_cmd(cell: str | None, seed: int, camera: str, overview: bool, grey: bool, output: str) -> None:
    """Write what a camera sees at the start of a run (thesis §4.3, §4.6)."""
    from pathlib import Path

    from sim.cellfile import CellError
    from sim.snapshot import start_frame, write_png
    from somass.atomic import OutputError, atomic_path, check_parent

    if Path(output).suffix.lower() != ".png":
        click.echo(f"{output}: error: the output must be a .png file", err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    try:
        check_parent(output)
    except OutputError as exc:
        _fail_output(exc)
    cell_path = _data_path("cell", cell)
    try:
        image = start_frame(cell_path, seed, "overview" if overview else camera, colour=not grey)
    except (CellError, ValueError) as exc:   # a bad cell file, or a cell without that camera
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    try:
        with atomic_path(output) as tmp:
            write_png(tmp, image)
    except OutputError as exc:
        _fail_output(exc)
    except OSError as exc:
        click.echo(f"{output}: error: {exc}", err=True)
        raise SystemExit(EXIT_FAILED)
    h, w = image.shape[:2]
    click.echo(f"wrote {output} ({w}x{h}, {'overview' if overview else camera}, seed {seed})")

# --- execution: run -----------------------------------------------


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


@cli.command("run")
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

# --- vision --------------------------------------------------------


def _window_option(ctx, param, value):
    if value is None:
        return None
    try:
        parts = [int(v) for v in value.split(",")]
    except ValueError:
        parts = []
    if len(parts) != 4 or parts[2] <= 0 or parts[3] <= 0:
        raise click.BadParameter(f"{value!r}: write x,y,w,h with whole numbers and w, h > 0")
    return tuple(parts)


@cli.command("vision")
@click.argument("image", type=click.Path(dir_okay=True))
@click.option("--window", callback=_window_option, default=None, metavar="X,Y,W,H",
              help="Look only inside this region (pixels; coordinates stay the full image's).")
@click.option("--method", type=click.Choice(["thesis", "otsu", "kittler"]), default="thesis", show_default=True,
              help="Threshold selection: the thesis's valley (§8.2.3), Otsu, or Kittler–Illingworth.")
@click.option("--threshold", type=click.IntRange(0, 254), default=None, help="Use this threshold instead.")
@click.option("-k", "k", type=click.IntRange(min=0), default=3, show_default=True,
              help="The start scan ignores objects not wider than k pixels (§8.3).")
@click.option("--close", type=click.IntRange(min=0), default=0, show_default=True,
              help="Close the binary image with an NxN square first (not the thesis's; for grainy wood).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object: threshold and objects.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Write the image with boundaries, corners and edges drawn.")
def vision_cmd(image: str, window, method: str, threshold: int | None, k: int, close: int, as_json: bool,
               output: str | None) -> None:
    """Run the chapter-8 visual routines on IMAGE and show what the modules would see."""
    import json

    from somass.vision.annotate import ImageFileError, check_output, draw, read_image, summary, write_image
    from somass.vision.pipeline import analyse

    try:
        if output:
            check_output(output)
        img = read_image(image)
    except ImageFileError as exc:
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    try:
        scene = analyse(img, window=window, threshold=threshold, method=method, k=k, close=close)
    except ValueError as exc:
        click.echo(f"{image}: error: {exc}", err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    if output:
        try:
            write_image(output, draw(img, scene))
        except ImageFileError as exc:
            click.echo(str(exc), err=True)
            raise SystemExit(EXIT_FAILED)
    if as_json:
        click.echo(json.dumps(scene.as_dict()))
    else:
        click.echo(summary(scene))
        if output:
            click.echo(f"wrote {output}")


# --- experiments ---------------------------------------------------


@cli.group("experiment")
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


def _emit_experiment(kind, report, output: str | None, as_json: bool) -> None:
    """Write an experiment's table to *output* (CSV) and print it: rows and a summary as JSON, or a text table.

    *kind* is the experiment's module (``csv_text``, ``rows``, ``table``), so
    every experiment reports the same way.
    """
    import json

    from somass.atomic import OutputError, write_text

    if output is not None:
        try:
            write_text(output, kind.csv_text(report))
        except OutputError as exc:
            click.echo(str(exc), err=True)
            raise SystemExit(EXIT_FAILED)
    if as_json:
        for row in kind.rows(report):
            click.echo(json.dumps(row))
        click.echo(json.dumps(report.summary()))
    else:
        click.echo(kind.table(report))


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

    from sim.cellfile import CellError
    from somass.atomic import OutputError, check_parent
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
    _emit_experiment(ra, report, output, as_json)
    raise SystemExit(EXIT_OK if not report.summary()["failures"] else EXIT_FAILED)



def _stereo_trials(cell: str, seed: int, lean: float | None, faults: tuple = ()):
    """The trial factory of the stereo stacking test: the composition root builds each trial's cell."""
    from sim.stereo_trial import trial
    from somass.experiments.stereo_stack import StackSetup

    def make(i: int) -> StackSetup:
        sc, grasps, verified, frames, sim_time, blind = trial(cell, seed + i, lean, faults)
        loc = sc.locations
        return StackSetup(sc.devices, loc["place"], loc["view"], grasps, verified, frames, sim_time, blind,
                          loc.get("grid_lo"), loc.get("grid_hi"))
    return make


#: ``--fault camera-bump`` on the stereo cell, written bare: a fixed camera turned 2° and shifted 10 mm
STEREO_BUMP = "camera-bump:2,10"


@experiment_group.command("stereo-stack")
@click.option("-n", "n", type=click.IntRange(min=1), default=10, show_default=True,
              help="Number of stacks (the thesis made 10).")
@click.option("--seed", type=int, default=1000, show_default=True,
              help="The first stack's seed; stack i has seed SEED+i (1000 on: seeds nobody tuned on).")
@click.option("--cell", "cell", default="stereo", show_default=True, help="The cell file or bundled cell name.")
@click.option("--blind", is_flag=True, help="Also send the RTX to each block by its own kinematics (§5.6).")
@click.option("--lean", "lean", default=None,
              help="Fix the lean of the RTX's vertical axis (degrees, 0-30; a list 0,5,10,15 runs each and prints "
                   "one table; default: drawn per seed, 0-5).")
@click.option("--jacobian", type=click.Choice(["once", "broyden", "grid"]), default="broyden", show_default=True,
              help="J: once per pick (§5.3), updated on the run (§9.2), or Domingo's stored grid (§5.7).")
@click.option("--fault", "faults", multiple=True,
              help=f"Inject a fault (sim/faults.py); bare camera-bump is {STEREO_BUMP} at a seeded time.")
@click.option("--json", "as_json", is_flag=True, help="Print the stacks as JSON; the last line is the summary.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="Also write the table as CSV.")
def stereo_stack_cmd(n: int, seed: int, cell: str, blind: bool, lean: str | None, jacobian: str, faults: tuple,
                     as_json: bool, output: str | None) -> None:
    """The stacking test of chapter 5 (thesis §5.5): grasp error and yaw from the truth at each grasp, moves per
    pick, stacks verified, the vision rate; with --blind, the RTX's kinematics alone beside it (§5.6)."""

    from sim.faults import FaultError, parse_all
    from somass.atomic import OutputError, check_parent
    from somass.experiments import stereo_stack as ss

    if output is not None:
        try:
            check_parent(output)
        except OutputError as exc:
            _fail_output(exc)
    leans: list[float | None] = [None]
    if lean is not None:
        try:
            leans = [float(v) for v in lean.split(",")]
        except ValueError:
            click.echo(f"error: --lean {lean!r}: expected degrees or a list such as 0,5,10,15", err=True)
            raise SystemExit(EXIT_BAD_INPUT)
        if any(not 0.0 <= v <= 30.0 for v in leans):
            click.echo(f"error: --lean {lean!r}: each lean must be in [0, 30] degrees", err=True)
            raise SystemExit(EXIT_BAD_INPUT)
    specs = tuple(STEREO_BUMP if f.strip().lower() == "camera-bump" else f for f in faults)
    try:
        parsed = parse_all(specs)
    except FaultError as exc:
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)
    fault = " ".join(f.text for f in parsed) or None

    def progress(items):
        with click.progressbar(items, label="stereo stacks", file=sys.stderr) as bar:
            yield from bar

    reports = {}
    for lv in leans:
        make = _stereo_trials(str(_data_path("cell", cell)), seed, lv, parsed)
        reports[lv] = ss.run(n, make, seed=seed, blind=blind, progress=progress, jacobian=jacobian, fault=fault,
                             lean=lv)
    report = reports[leans[0]] if len(leans) == 1 else ss.LeanSeries(reports)
    _emit_experiment(ss, report, output, as_json)
    raise SystemExit(EXIT_OK if report.summary()["verified"] == n * len(leans) else EXIT_FAILED)


def _triangle_trials(cell: str, seed: int):
    """The trial factory of the triangles test: the composition root builds each trial's cell and cards."""
    from sim.cellfile import load
    from sim.triangles import TrianglesCellError, check, trial
    from somass.experiments.stereo_triangles import TriangleSetup

    try:
        check(load(cell))
    except TrianglesCellError as exc:
        click.echo(str(exc), err=True)
        raise SystemExit(EXIT_BAD_INPUT)

    def make(i: int) -> TriangleSetup:
        sc, tip_error, frames, sim_time = trial(cell, seed + i)
        return TriangleSetup(sc.devices, tip_error, frames, sim_time)
    return make


@experiment_group.command("stereo-triangles")
@click.option("-n", "n", type=click.IntRange(min=1), default=12, show_default=True,
              help="Number of runs (the thesis made a dozen).")
@click.option("--seed", type=int, default=1000, show_default=True,
              help="The first run's seed; run i has seed SEED+i (1000 on: seeds nobody tuned on).")
@click.option("--cell", "cell", default="stereo-triangles", show_default=True,
              help="The cell file or bundled cell name.")
@click.option("--json", "as_json", is_flag=True, help="Print the runs as JSON; the last line is the summary.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="Also write the table as CSV.")
def stereo_triangles_cmd(n: int, seed: int, cell: str, as_json: bool, output: str | None) -> None:
    """Conkie's triangles (thesis §5.3.1, figure 5-2): the hand's triangle's tip onto the table's; tip-to-tip
    error from the truth (mean, sd, max) and iterations, beside the thesis's 1.2 mm in 12 runs, ~8 iterations."""
    from somass.atomic import OutputError, check_parent
    from somass.experiments import stereo_triangles as st

    if output is not None:
        try:
            check_parent(output)
        except OutputError as exc:
            _fail_output(exc)

    def progress(items):
        with click.progressbar(items, label="triangle runs", file=sys.stderr) as bar:
            yield from bar

    report = st.run(n, _triangle_trials(str(_data_path("cell", cell)), seed), seed=seed, progress=progress)
    _emit_experiment(st, report, output, as_json)
    raise SystemExit(EXIT_OK if not report.summary()["failures"] else EXIT_FAILED)


def _active_trials(cell: str, seed: int):
    """The trial factory of chapter 6's stacking test: the composition root builds each trial's cell."""
    from sim.active_score import trial
    from somass.experiments.stack_two_blocks import ActiveSetup

    def make(i: int) -> ActiveSetup:
        t = trial(cell, seed + i)
        return ActiveSetup(t.devices, t.occluded, t.releases, t.stops, t.score)
    return make


@experiment_group.command("stack-two-blocks")
@click.option("-n", "n", type=click.IntRange(min=1), default=10, show_default=True, help="Number of stacks.")
@click.option("--seed", type=int, default=1000, show_default=True,
              help="The first stack's seed; stack i has seed SEED+i (1000 on: seeds nobody tuned on).")
@click.option("--cell", "cell", default="active", show_default=True, help="The cell file or bundled cell name.")
@click.option("--view-gap", "view_gap", type=click.Choice(["tilt", "edges"]), default="tilt", show_default=True,
              help="The side view for mating: the thesis's (tilt) or §7.5's (the gap edges parallel).")
@click.option("--json", "as_json", is_flag=True, help="Print the stacks as JSON; the last line is the summary.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None, help="Also write the table as CSV.")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Run the stacks in this many worker processes (as somass trials; default: one after another).")
@click.option("--db", "db", type=click.Path(dir_okay=False), default=None,
              help="Store each stack in this results database (as somass trials); a second run resumes.")
def stack_two_blocks_cmd(n: int, seed: int, cell: str, view_gap: str, as_json: bool, output: str | None,
                         workers: int | None = None, db: str | None = None) -> None:
    """The stacking test of chapter 6 (thesis §6.9): stacking error and gap before release from the truth,
    moves per goal, occluded starts resolved, the feedback rates, beside the thesis's figures."""
    from somass.atomic import OutputError, check_parent
    from somass.experiments import stack_two_blocks as st

    if output is not None:
        try:
            check_parent(output)
        except OutputError as exc:
            _fail_output(exc)
    try:
        report = st.command(n, seed, str(_data_path("cell", cell)), view_gap, active_trial, workers or 1, db,
                            lambda msg: click.echo(msg, err=True))
    except st.CommandError as exc:
        click.echo(str(exc), err=True)
        raise SystemExit(exc.code)
    _emit_experiment(st, report, output, as_json)
    raise SystemExit(EXIT_OK if report.summary()["verified"] == n else EXIT_FAILED)


def active_trial(spec: dict, index: int) -> dict:
    """Stack *index* of chapter 6's stacking test as JSON data (module-level: a pool worker gets it by reference)."""
    from somass.experiments import stack_two_blocks as st

    return st.seed_trial(_active_trials(spec["cell"], spec["seed"]), spec["view_gap"], index)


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

# --- trials at scale: trials, trials report -----------------------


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


def trial_run(spec: dict, seed: int) -> dict:
    """One trial of ``somass trials``: the run's JSON summary for *seed* (module-level: pickled by reference)."""
    from somass.trials.runner import run_one

    return run_one(spec, seed, open_session)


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


class _TrialsGroup(click.Group):
    """``somass trials PLAN …`` runs trials; ``somass trials report DB`` reads them (a plan named
    ``report`` is written ``./report``)."""

    def parse_args(self, ctx, args):
        if args and args[0] not in self.commands and args[0] not in ("-h", "--help"):
            args = ["run", *args]
        return super().parse_args(ctx, args)


@cli.group("trials", cls=_TrialsGroup)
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


def main() -> None:
    cli()
