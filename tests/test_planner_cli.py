"""``somass solve`` and ``somass show`` as a user runs them (docs/planner.md)."""
from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass.cli import cli
from somass.planner.picture import COLOURS

ROOT = Path(__file__).resolve().parents[1]
SHAPES = ROOT / "plans" / "shapes"


def test_solve_cube_count():
    r = CliRunner().invoke(cli, ["solve", str(SHAPES / "cube.shape"), "--count"])
    assert r.exit_code == 0
    assert "240 unique" in r.output and "11520 labelled" in r.output and "order 48" in r.output


def test_solve_json_and_limit():
    r = CliRunner().invoke(cli, ["solve", str(SHAPES / "sofa.shape"), "--json", "--limit", "3"])
    assert r.exit_code == 0
    d = json.loads(r.output)
    assert d["unique"] == 3 and d["complete"] is False and len(d["solutions"]) == 3
    for sol in d["solutions"]:
        assert sorted(sol) == [f"b{i}" for i in range(1, 8)]
        assert sum(len(v) for v in sol.values()) == 27


def test_solve_lists_layers():
    r = CliRunner().invoke(cli, ["solve", str(SHAPES / "chair.shape"), "--limit", "1"])
    assert r.exit_code == 0
    layers = [l for l in r.output.splitlines() if l.startswith("z=")]
    assert len(layers) == 5   # the chair is five layers high


def test_solve_no_solution_exits_1(tmp_path):
    f = tmp_path / "slab.shape"
    f.write_text("name: slab\n" + "#########\n" * 3)
    r = CliRunner().invoke(cli, ["solve", str(f)])
    assert r.exit_code == 1 and "no solution" in r.output


@pytest.mark.parametrize("args", [[], ["--solution", "1"]])
def test_show_writes_a_coloured_png(tmp_path, args):
    import matplotlib.image as mpimg
    import numpy as np

    out = tmp_path / "fig.png"
    r = CliRunner().invoke(cli, ["show", str(SHAPES / "chair.shape"), "-o", str(out), *args])
    assert r.exit_code == 0, r.output
    img = mpimg.imread(out)[..., :3]
    assert img.shape[0] > 100 and img.shape[1] > 100
    # the top faces are drawn in the pieces' own colours (unshaded), or in wood grey for the bare figure
    names = [n for n in COLOURS if n is not None] if args else [None]
    for n in names:
        rgb = np.array([int(COLOURS[n][i:i + 2], 16) / 255 for i in (1, 3, 5)])
        assert (np.abs(img - rgb).max(axis=2) < 0.02).sum() > 50, f"no {n} face in the picture"


def test_show_solution_out_of_range_exits_2(tmp_path):
    r = CliRunner().invoke(cli, ["show", str(SHAPES / "sofa.shape"), "--solution", "99", "-o", str(tmp_path / "x.png")])
    assert r.exit_code == 2 and "only 26 unique" in r.output
