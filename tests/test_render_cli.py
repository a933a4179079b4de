"""``somass render``: a believable start frame, the same bytes for the same seed, clear errors."""
import cv2
import numpy as np
import pytest
from click.testing import CliRunner

from camera_fake import CELL
from somass.cli import cli


def run(*args):
    return CliRunner().invoke(cli, ["render", *args])


def test_the_same_seed_writes_the_same_file_and_another_seed_differs(tmp_path):
    a, b, c = (tmp_path / f"{n}.png" for n in "abc")
    for path, seed in ((a, 1), (b, 1), (c, 2)):
        r = run("--seed", str(seed), "-o", str(path))
        assert r.exit_code == 0, r.output
    assert a.read_bytes() == b.read_bytes()
    assert a.read_bytes() != c.read_bytes()
    img = cv2.imread(str(a))
    assert img.shape == (512, 512, 3)


def test_the_start_frame_shows_the_hand_its_fingertips_and_its_marker(tmp_path):
    out = tmp_path / "a.png"
    assert run("--seed", "1", "-o", str(out)).exit_code == 0
    img = cv2.imread(str(out)).astype(int)
    b, g, r = img[..., 0], img[..., 1], img[..., 2]
    green = (g > 120) & (g > 2 * b) & (g > 2 * r)
    assert green.sum() > 100                                   # the marker
    white = (img.min(axis=2) > 170)
    assert white.sum() > 50                                    # the fingertips
    woody = (r > g) & (g > b) & (r > 90)
    assert woody.sum() > 200                                   # some wood


@pytest.mark.parametrize("args", [["--overview"], ["--camera", "left"], ["--camera", "right", "--grey"]])
def test_the_other_cameras(tmp_path, args):
    out = tmp_path / "v.png"
    r = run(*args, "--seed", "3", "-o", str(out))
    assert r.exit_code == 0, r.output
    img = cv2.imread(str(out), cv2.IMREAD_UNCHANGED)
    assert img.shape[:2] == ((600, 800) if "--overview" in args else (512, 512))
    assert (img.ndim == 2) == ("--grey" in args)


def test_a_bad_cell_field_is_named_and_no_file_is_written(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(CELL.read_text().replace("focal = [850.0, 950.0]", 'focal = "wide"'))
    out = tmp_path / "z.png"
    r = run("--cell", str(bad), "-o", str(out))
    assert r.exit_code == 2
    assert "error: field camera.focal: " in r.output and str(bad) in r.output
    assert "Traceback" not in r.output and not out.exists()


@pytest.mark.parametrize("args, words", [
    (["-o", "x.jpg"], "must be a .png"),
    (["-o", "/no/such/dir/x.png"], "no such directory"),
    (["--cell", "/no/such.toml", "-o", "x.png"], "no such cell file"),
])
def test_bad_usage_exits_2(tmp_path, args, words, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = run(*args)
    assert r.exit_code == 2 and words in r.output


def test_an_existing_file_is_replaced_whole(tmp_path):
    out = tmp_path / "a.png"
    out.write_bytes(b"old")
    assert run("--seed", "4", "-o", str(out)).exit_code == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [p for p in tmp_path.iterdir() if p.name != "a.png"]   # no temporary left behind
