"""Every file a command writes gets the mode a plain ``open()`` would give it: 0o666 & ~umask (somass.atomic).

Writes go through a temporary file beside the target (all or nothing), and
``tempfile.mkstemp`` makes those 0o600; the helper gives the result the
user's mode.  Checked under two umasks, and for the parent folders: a
missing one is refused by name (exit 2) by every output option alike.
"""
from __future__ import annotations

import os
import stat

import pytest
from click.testing import CliRunner

from somass.atomic import OutputError, atomic_open, umask_mode, write_text
from somass.cli import cli

UMASKS = [0o022, 0o077]


@pytest.fixture
def umask(request):
    old = os.umask(request.param)
    yield request.param
    os.umask(old)


def mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def invoke(*args):
    r = CliRunner().invoke(cli, [str(a) for a in args])
    assert r.exit_code == 0, r.output[-1500:]
    return r


@pytest.mark.parametrize("umask", UMASKS, indirect=True)
def test_every_output_follows_the_umask(umask, tmp_path):
    want = 0o666 & ~umask
    plan = tmp_path / "p.txt"
    invoke("plan", "chair", "-o", plan)
    invoke("show", "chair", "-o", tmp_path / "s.png")
    invoke("render", "-o", tmp_path / "r.png")
    invoke("vision", tmp_path / "r.png", "-o", tmp_path / "v.png")
    one = tmp_path / "one.txt"
    one.write_text("CALL sinit()\n")
    invoke("run", one, "--trace", tmp_path / "t.jsonl", "--video", tmp_path / "v.mp4",
           "--frames", tmp_path / "frames", "--fps", "1")
    files = ["p.txt", "s.png", "r.png", "v.png", "t.jsonl", "v.mp4"]
    assert {f: oct(mode(tmp_path / f)) for f in files} == {f: oct(want) for f in files}
    frames = sorted((tmp_path / "frames").iterdir())
    assert frames and all(mode(f) == want for f in frames)
    assert mode(tmp_path / "frames") == 0o777 & ~umask
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".somass-")]  # no temporary file left


@pytest.mark.parametrize("umask", UMASKS, indirect=True)
def test_the_accuracy_table_follows_the_umask(umask, tmp_path):
    r = CliRunner().invoke(cli, ["experiment", "reach-accuracy", "-n", "1", "-o", str(tmp_path / "acc.csv")])
    assert r.exit_code in (0, 1), r.output
    assert mode(tmp_path / "acc.csv") == 0o666 & ~umask


@pytest.mark.parametrize("args", [
    ["plan", "chair", "-o", "{d}/p.txt"],
    ["show", "chair", "-o", "{d}/s.png"],
    ["render", "-o", "{d}/r.png"],
    ["run", "plan56", "--trace", "{d}/t.jsonl"],
    ["run", "plan56", "--video", "{d}/v.mp4"],
    ["run", "plan56", "--frames", "{d}/frames"],
    ["experiment", "reach-accuracy", "-n", "1", "-o", "{d}/a.csv"],
])
def test_a_missing_parent_folder_is_refused_by_name_and_not_made(args, tmp_path):
    missing = tmp_path / "no" / "such"
    r = CliRunner().invoke(cli, [a.format(d=missing) for a in args])
    assert r.exit_code == 2, r.output
    assert "error: no such directory" in r.output and str(missing.parent) in r.output
    assert not (tmp_path / "no").exists()


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "keep.txt"
    target.write_text("old\n")
    with pytest.raises(RuntimeError):
        with atomic_open(target) as fh:
            fh.write("half")
            raise RuntimeError("interrupted")
    assert target.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["keep.txt"]


def test_the_helper_names_what_it_cannot_write(tmp_path):
    with pytest.raises(OutputError, match=r"x\.txt: error: no such directory"):
        write_text(tmp_path / "none" / "x.txt", "text")
    with pytest.raises(OutputError, match="is a directory"):
        write_text(tmp_path, "text")


@pytest.mark.parametrize("umask", UMASKS, indirect=True)
def test_umask_mode_reads_the_umask_without_changing_it(umask):
    assert umask_mode() == 0o666 & ~umask
    assert os.umask(umask) == umask  # still what the fixture set
