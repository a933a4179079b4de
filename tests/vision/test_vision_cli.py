"""``somass vision IMAGE [--window] [--json] [-o]`` on drawn scenes, and its errors."""
import json
import math

import cv2
import numpy as np
import pytest
from click.testing import CliRunner

from somass.cli import cli
from somass.vision import synth

POLYS = [synth.square(70, 70, 50, 10), synth.ell(170, 150, 25, 30)]


@pytest.fixture(scope="module")
def scene_png(tmp_path_factory):
    img = synth.draw(np.random.default_rng(0), POLYS, look=synth.Look(grain=20, shadow=14, noise=4))
    p = tmp_path_factory.mktemp("img") / "scene.png"
    cv2.imwrite(str(p), img)
    return p


def run(*args):
    return CliRunner().invoke(cli, ["vision", *map(str, args)])


def test_json_reports_the_right_objects_corners_and_areas(scene_png):
    r = run(scene_png, "--json")
    assert r.exit_code == 0, r.output
    out = json.loads(r.output)
    assert set(out) >= {"threshold", "objects"}
    assert 30 < out["threshold"] < 150
    objs = out["objects"]
    assert len(objs) == 2
    assert objs[0]["area"] >= objs[1]["area"]
    for p in POLYS:
        cx, cy = synth.polygon_centroid(p)
        o = min(objs, key=lambda o: math.hypot(o["centroid"][0] - cx, o["centroid"][1] - cy))
        assert math.hypot(o["centroid"][0] - cx, o["centroid"][1] - cy) < 1.5
        assert o["area"] == pytest.approx(synth.polygon_area(p), rel=0.03)
        assert len(o["corners"]) == len(p)
        for v in p:
            assert min(math.hypot(c[0] - v[0], c[1] - v[1]) for c in o["corners"]) < 3
        assert len(o["edges"]) == len(p)
        for key in ("perimeter", "orientation_deg", "eccentricity"):
            assert isinstance(o[key], (int, float))


def test_window_and_annotated_output(scene_png, tmp_path):
    out = tmp_path / "ann.png"
    r = run(scene_png, "--window", "20,20,100,100", "--json", "-o", out)
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["window"] == [20, 20, 100, 100] and len(d["objects"]) == 1
    img = cv2.imread(str(out))
    assert img is not None and img.shape == (256, 256, 3)
    # something was drawn in colour (grey input, so any coloured pixel is annotation)
    assert np.count_nonzero((img[..., 0] != img[..., 1]) | (img[..., 1] != img[..., 2])) > 100


def test_text_output(scene_png):
    r = run(scene_png)
    assert r.exit_code == 0
    assert r.output.startswith("threshold ") and "2 object(s)" in r.output and "corners (" in r.output


@pytest.mark.parametrize("method", ["otsu", "kittler"])
def test_other_threshold_methods(scene_png, method):
    r = run(scene_png, "--json", "--method", method)
    assert r.exit_code == 0
    d = json.loads(r.output)
    assert d["method"] == method and len(d["objects"]) == 2


def test_bad_inputs_exit_2_with_a_message(scene_png, tmp_path):
    junk = tmp_path / "junk.png"
    junk.write_text("not an image")
    cases = [
        ((tmp_path / "missing.png",), "no such file"),
        ((junk,), "not an image file"),
        ((tmp_path,), "is a directory"),
        ((scene_png, "--window", "1,2,3"), "x,y,w,h"),
        ((scene_png, "--window", "a,b,c,d"), "x,y,w,h"),
        ((scene_png, "--window", "900,900,10,10"), "does not overlap"),
        ((scene_png, "-o", tmp_path / "out.txt"), "must end in"),
        ((scene_png, "-o", tmp_path / "nodir" / "out.png"), "no such directory"),
    ]
    for args, msg in cases:
        r = run(*args)
        assert r.exit_code == 2, (args, r.output)
        assert msg in r.output, (args, r.output)
        assert "Traceback" not in r.output


def test_a_failed_run_leaves_an_existing_output_alone(scene_png, tmp_path):
    out = tmp_path / "keep.png"
    out.write_bytes(b"precious")
    r = run(tmp_path / "missing.png", "-o", out)
    assert r.exit_code == 2
    assert out.read_bytes() == b"precious"


def test_colour_and_16_bit_images(tmp_path):
    img = synth.draw(np.random.default_rng(1), [synth.square(64, 64, 40, 20)], size=(128, 128))
    colour = tmp_path / "c.png"
    cv2.imwrite(str(colour), cv2.merge([img, img, img]))
    deep = tmp_path / "d.png"
    cv2.imwrite(str(deep), img.astype(np.uint16) * 257)
    for p in (colour, deep):
        r = run(p, "--json")
        assert r.exit_code == 0, r.output
        assert len(json.loads(r.output)["objects"]) == 1


def test_close_option_mends_grain_notches(tmp_path):
    img = synth.draw(np.random.default_rng(3), [synth.square(64, 64, 60, 15)], size=(128, 128))
    for x in range(40, 90, 6):                   # dark grain lines cutting into the part's edge
        cv2.line(img, (x, 30), (x + 4, 50), 20, 1)
    p = tmp_path / "grain.png"
    cv2.imwrite(str(p), img)
    plain = json.loads(run(p, "--json").output)["objects"][0]
    closed = json.loads(run(p, "--json", "--close", "3").output)["objects"][0]
    assert len(closed["corners"]) == 4
    assert len(plain["corners"]) > 4
