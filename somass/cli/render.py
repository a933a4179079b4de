"""``somass render``: what a camera sees at the start of a run (thesis §4.3, §4.6)."""
from __future__ import annotations

import click

from somass.cli.common import EXIT_BAD_INPUT, EXIT_FAILED, _data_path, _fail_output


@click.command("render")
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
