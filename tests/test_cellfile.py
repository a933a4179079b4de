"""The one cell loader (somass/cellfile; docs/cell.md): located errors, the same words in every command, limits.

A mistake anywhere in a cell file, in a field the software reads or in one
only the simulator reads, is reported at the line of its key, with its
field, identically by ``check``, ``plan``, ``run`` and ``render``, exit 2 and
no traceback.  The bad values of the fuzz campaign (nesting, huge integers,
NaN, a tolerance as large as the cube, a physics step pymunk cannot take) are
each such an error, never an abort.
"""
from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from click.testing import CliRunner

from sim.cellfile import SIM_KEYS, load
from somass.cellfile import CellFileError, NominalCell, document_from_mapping, load_cell, nominal_cell, parse_cell
from somass.cellfile.load import MAX_BYTES
from somass.cli import cli

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = (ROOT / "plans" / "cells" / "default.toml").read_text(encoding="utf-8")
CHAIR = str(ROOT / "plans" / "shapes" / "chair.shape")


def _line_of(text: str, fragment: str) -> int:
    """The 1-based line of the first line of *text* that starts with *fragment*."""
    for n, line in enumerate(text.splitlines(), start=1):
        if line.startswith(fragment):
            return n
    raise AssertionError(f"{fragment!r} is not in the cell")


def _commands(cell: str, tmp: Path) -> list[list[str]]:
    return [["check", "--cell", cell], ["plan", CHAIR, "--cell", cell], ["run", "chair", "--cell", cell],
            ["render", "--cell", cell, "-o", str(tmp / "r.png")]]


def _invoke(args: list[str]):
    r = CliRunner().invoke(cli, args)
    return r.exit_code, r.output


# (edit of the default cell, the fragment that starts the edited line, the field named)
LOCATED = [
    (("get = [260.0, 480.0, 60.0, 0.0]", "get = [260.0]"), "get = [260.0]", "parts.b4.get"),
    (("cube = 30.0 ", "cube = \"big\" "), "cube = \"big\"", "cube"),
    (("open_width = 60.0", "open_width = 20.0"), "open_width = 20.0", "hand.open_width"),
    (("step = 0.008", "step = 1e9"), "step = 1e9", "physics.step"),
    (("focal = [850.0, 950.0]", "focal = [950.0, 850.0]"), "focal = [950.0, 850.0]", "camera.focal"),
    (("mu_table = 0.4", "mu_table = 0.4\nmu_tabel = 0.3"), "mu_tabel = 0.3", "physics.mu_tabel"),
    (("rtx = [\"eye\"]", "rtx = [\"eye\", \"spare\"]"), "rtx = [\"eye\", \"spare\"]", "devices.heads.rtx"),
    (("camera = \"eye\"", "camera = \"nose\""), "camera = \"nose\"", "devices.camera"),
    (("xy = 30.0", "xy = -3.0"), "xy = -3.0", "disturbance.xy"),
]


@pytest.mark.parametrize("edit,fragment,field", LOCATED, ids=[f for _, _, f in LOCATED])
def test_a_mistake_at_line_n_is_reported_at_line_n_in_every_command(edit, fragment, field, tmp_path):
    text = DEFAULT.replace(*edit, 1)
    assert text != DEFAULT
    cell = tmp_path / "x.toml"
    cell.write_text(text, encoding="utf-8")
    line = _line_of(text, fragment)
    outputs = []
    for args in _commands(str(cell), tmp_path):
        code, out = _invoke(args)
        assert code == 2, (args, out)
        assert "Traceback" not in out
        outputs.append(out)
    first = outputs[0].splitlines()[0]
    assert first.startswith(f"{cell}:{line}:1: error: field {field}: "), first
    assert all(o == outputs[0] for o in outputs), outputs     # the same words, whichever command
    assert not (tmp_path / "r.png").exists()


def test_bad_toml_is_located_by_the_parser(tmp_path):
    cell = tmp_path / "x.toml"
    cell.write_text(DEFAULT + "\n[oops\n", encoding="utf-8")
    with pytest.raises(CellFileError) as e:
        load_cell(cell)
    assert e.value.line == DEFAULT.count("\n") + 2 and "bad TOML" in str(e.value)


# The cell-value reproducers of the fuzz campaign: (edit, line fragment, the words the message must have).
REPRODUCERS = [
    (("get = [260.0, 480.0, 60.0, 0.0]", "get = " + "[" * 500 + "]" * 500), "get = [[[", "nested 500 deep"),
    (("cube = 30.0 ", "cube = " + "9" * 4301 + " "), "cube = 999", "a number too long to read"),
    (("cube = 30.0 ", "cube = 1" + "0" * 400 + " "), "cube = 1000", "field cube: expected a finite number"),
    (("cube = 0.3\n", "cube = 100.0\n"), "cube = 100.0", "field tolerance.cube: ±100 mm is not small beside the cube"),
    (("step = 0.008", "step = 1e9"), "step = 1e9", "field physics.step: 1e+09 is outside [0.001, 0.02]"),
    (("step = 0.008", "step = 1e-9"), "step = 1e-9", "field physics.step: 1e-09 is outside"),
    (("cube = 30.0 ", "cube = nan "), "cube = nan", "field cube: expected a finite number, got nan"),
    (("centre = [0.0, 200.0, 0.0, 0.0]", "centre = [0, 0, 0, inf]"), "centre = [0, 0, 0, inf]",
     "field locations.centre: expected 4 numbers"),
    (("centre = [0.0, 200.0, 0.0, 0.0]", "centre = [5000.0, 0.0, 0.0, 0.0]"), "centre = [5000.0",
     "beyond its reach"),
    (("coarse = 10", "coarse = 2.5"), "coarse = 2.5", "field physics.coarse: expected a whole number"),
]


@pytest.mark.parametrize("edit,fragment,words", REPRODUCERS, ids=[w[:30] for _, _, w in REPRODUCERS])
def test_bad_cell_values_are_located_errors_in_every_command(edit, fragment, words, tmp_path):
    text = DEFAULT.replace(*edit, 1)
    assert text != DEFAULT
    cell = tmp_path / "x.toml"
    cell.write_text(text, encoding="utf-8")
    line = _line_of(text, fragment)
    for args in _commands(str(cell), tmp_path):
        code, out = _invoke(args)
        assert code == 2 and "Traceback" not in out, (args, out)
        first = out.splitlines()[0]
        assert first.startswith(f"{cell}:{line}:") and ": error: " in first and words in first, (args, first)


def test_a_physics_step_the_physics_cannot_take_does_not_abort_the_process(tmp_path):
    cell = tmp_path / "x.toml"
    cell.write_text(DEFAULT.replace("step = 0.008", "step = 1e9"), encoding="utf-8")
    p = subprocess.run([sys.executable, "-m", "somass", "run", "chair", "--cell", str(cell), "--seed", "3"],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert p.returncode == 2, (p.returncode, p.stderr)       # not 134 (an abort inside pymunk), not a hang
    assert "field physics.step" in p.stderr and "Traceback" not in p.stderr


@pytest.mark.parametrize("kind", ["directory", "fifo", "device", "too large", "missing"])
def test_a_cell_file_is_read_bounded_and_regular_files_only(kind, tmp_path):
    if kind == "directory":
        path, words = tmp_path, "is a directory"
    elif kind == "fifo":
        path, words = tmp_path / "c.toml", "named pipe (FIFO)"
        os.mkfifo(path)
    elif kind == "device":
        path, words = Path("/dev/zero"), "character device"
    elif kind == "too large":
        path, words = tmp_path / "c.toml", "too large"
        path.write_text(DEFAULT + "#" * MAX_BYTES, encoding="utf-8")
    else:
        path, words = tmp_path / "none.toml", "no such"
    with pytest.raises(CellFileError) as e:
        load_cell(path)
    assert words in str(e.value) and str(path) in str(e.value)
    code, out = _invoke(["check", "--cell", str(path)])
    assert code == 2 and words in out and "Traceback" not in out


def test_the_nominal_cell_carries_no_truth():
    nominal_fields = {f.name for f in dataclasses.fields(NominalCell)}
    assert not nominal_fields & SIM_KEYS
    full = load_cell(ROOT / "plans" / "cells" / "default.toml")
    # the simulator's sections removed, or changed, leave the nominal cell as it was
    data = tomllib.loads(DEFAULT)
    for key in SIM_KEYS:
        data.pop(key, None)
    stripped = nominal_cell(document_from_mapping(data, full.path))
    changed = parse_cell(DEFAULT.replace("xy = 30.0", "xy = 3.0").replace("accuracy = 0.3", "accuracy = 9.0"), full.path)
    for other in (stripped, changed):
        assert other.places == full.places and other.parts == full.parts and other.hand == full.hand
        assert other.edge == full.edge and other.devices == full.devices and other.constants == full.constants
    # the hand and edge sizes only: nothing of the simulator's build of them
    assert {f.name for f in dataclasses.fields(full.hand)} == {"open_width", "finger_thickness", "finger_width",
                                                               "tip_length"}
    assert {f.name for f in dataclasses.fields(full.edge)} == {"fitted", "length", "thickness"}


def test_the_views_agree_with_the_simulator():
    from somass.lang.cellnames import load_cell_names
    from somass.planner.cellfile import load_planner_cell

    path = ROOT / "plans" / "cells" / "default.toml"
    spec, names, planner = load(path), load_cell_names(path), load_planner_cell(path)
    assert spec.cube == planner.cube == names.get("cube").value == 30.0
    assert spec.gap == planner.gap == names.get("gap").value == 2.0
    for part, p in spec.parts.items():
        assert names.get(f"{part}.get").value.position == p.get[:3]
        assert planner.presentations[part].cubes == p.cubes
    assert planner.finger_thickness == spec.hand.finger_thickness == 8.0


@pytest.mark.parametrize("text,line,field", [
    ('cube = 30.0\n[parts.b1]\npiece = "ell"\nget = [0, 300, 60]\ncubes = [[0, 0, 0], [1, 0, 0]]\n'
     '[parts."b2"]\npiece = "x"\nget = [1, 2]\ncubes = [[0, 0, 0]]\n', 8, "parts.b2.get"),
    ('cube = 30.0\nhand = { open_width = 10.0 }\n[parts.b1]\npiece = "x"\nget = [0, 300, 60]\ncubes = [[0, 0, 0]]\n',
     2, "hand.open_width"),
    ('cube = 30.0\n[parts.b1]\npiece = "x"\ncubes = [[0, 0, 0]]\n', 2, "parts.b1.get"),
    ('cube = 30.0\nname = """\ncubes = a key inside a string\n"""\n[parts.b1]\npiece = "x"\n'
     'get = [0, 300, 60]\ncubes = [[0, 0, 0], [0, 0, 0]]\n', 8, "parts.b1.cubes"),
])
def test_keys_are_located_through_dotted_quoted_inline_and_missing_keys(text, line, field):
    with pytest.raises(CellFileError) as e:
        parse_cell(text, "c.toml")
    assert (e.value.field, e.value.line) == (field, line), str(e.value)
