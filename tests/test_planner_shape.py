"""The .shape format (docs/shapes.md): parsing, round trip, and FILE:LINE errors (exit 2, no traceback)."""
from __future__ import annotations

import glob
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass.cli import cli
from somass.planner.shape import ShapeError, load_shape, parse_shape

ROOT = Path(__file__).resolve().parents[1]
SHAPES = sorted(glob.glob(str(ROOT / "plans" / "shapes" / "*.shape")))
CUBE_LAYER = "###\n###\n###\n"


def test_orientation_bottom_first_north_first():
    s = parse_shape("name: t\n#..\n...\n\n##.\n...\n\n.#.\n.#.\n", require_soma=False)
    # layer 1 (z=0): '#' in the first (north, y=1) row, x=0; the last layer reaches south (y=0)
    assert s.cells == ((0, 1, 0), (0, 1, 1), (1, 0, 2), (1, 1, 1), (1, 1, 2))
    assert s.name == "t"


def test_comments_and_margins():
    text = "; a comment\nname: c   ; trailing\n" + "\n".join([CUBE_LAYER] * 3)
    s = parse_shape(text)
    assert len(s.cells) == 27 and s.extent == (3, 3, 3) and s.name == "c"


@pytest.mark.parametrize("path", SHAPES, ids=lambda p: Path(p).stem)
def test_every_figure_loads_and_round_trips(path):
    s = load_shape(path)
    assert len(s.cells) == 27
    assert parse_shape(s.to_text()).cells == s.cells


BAD = [
    # (text, line, fragment of the message)
    ("name: x\n##x\n", 2, "unknown character 'x'"),
    ("###\n##\n###\n\n" + CUBE_LAYER * 0, 2, "ragged row"),
    ("\n".join([CUBE_LAYER] * 2), 1, "18 cells"),
    ("\n".join([CUBE_LAYER] * 3) + "\n#..\n...\n...\n", 1, "28 cells"),
    ("###.###\n###.###\n###.###\n\n###....\n###....\n###....\n", 1, "2 disconnected pieces"),
    ("; only a comment\n", 1, "no layers"),
    ("###\n###\n\n###\n", 4, "layer 2 has 1 rows"),
    (CUBE_LAYER + "name: late\n", 4, "'name:' must come before"),
]


@pytest.mark.parametrize("text,line,fragment", BAD, ids=[b[2] for b in BAD])
def test_bad_shapes_name_the_line(text, line, fragment):
    with pytest.raises(ShapeError) as e:
        parse_shape(text, "bad.shape")
    assert e.value.line == line
    assert fragment in str(e.value)
    assert str(e.value).startswith(f"bad.shape:{line}")


@pytest.mark.parametrize("text,line,fragment", BAD, ids=[b[2] for b in BAD])
@pytest.mark.parametrize("command", ["solve", "plan", "show"])
def test_cli_bad_shape_exits_2(tmp_path, text, line, fragment, command):
    f = tmp_path / "bad.shape"
    f.write_text(text)
    args = [command, str(f)] + (["-o", str(tmp_path / "x.png")] if command == "show" else [])
    r = CliRunner().invoke(cli, args)
    assert r.exit_code == 2, r.output
    assert f"bad.shape:{line}" in r.output and "error:" in r.output
    assert "Traceback" not in r.output


def test_missing_file_exits_2(tmp_path):
    r = CliRunner().invoke(cli, ["solve", str(tmp_path / "nope.shape")])
    assert r.exit_code == 2 and "cannot read" in r.output


def test_unreadable_paths_are_refused_by_the_loader(tmp_path):
    """The loader reads through the bounded reader: devices, directories and huge files are named, not read."""
    from somass.planner.shape import ShapeError, load_shape

    big = tmp_path / "big.shape"
    with open(big, "wb") as fh:
        fh.truncate(1 << 30)
    for path, fragment in [("/dev/zero", "character device"), (tmp_path, "directory"), (big, "too large"),
                           (tmp_path / "nope.shape", "cannot read the file: no such file")]:
        with pytest.raises(ShapeError) as ei:
            load_shape(path)
        assert fragment in str(ei.value) and str(ei.value).startswith(f"{path}:1:")
