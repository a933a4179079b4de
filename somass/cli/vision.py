"""``somass vision``: the chapter-8 visual routines on an image file (thesis chapter 8)."""
from __future__ import annotations

import click

from somass.cli.common import EXIT_BAD_INPUT, EXIT_FAILED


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


@click.command("vision")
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
