"""somass run --video says when it could not write H.264, and --frames says how much it wrote."""
from __future__ import annotations

import os

import cv2
import numpy as np
from click.testing import CliRunner

from somass.cli import cli


def _has_avc1(tmp_path) -> bool:
    probe = tmp_path / "probe.mp4"
    w = cv2.VideoWriter(str(probe), cv2.VideoWriter_fourcc(*"avc1"), 5, (64, 48))
    ok = w.isOpened()
    if ok:
        w.write(np.zeros((48, 64, 3), np.uint8))
    w.release()
    return ok


def test_video_is_h264_or_says_it_fell_back_and_frames_say_their_size(tmp_path):
    video, frames = tmp_path / "run.mp4", tmp_path / "frames"
    r = CliRunner().invoke(cli, ["run", "chair", "--seed", "3", "--fps", "0.05", "--video", str(video),
                                 "--frames", str(frames)], catch_exceptions=False)
    assert r.exit_code == 0
    fourcc = int(cv2.VideoCapture(str(video)).get(cv2.CAP_PROP_FOURCC))
    codec = "".join(chr((fourcc >> 8 * i) & 0xFF) for i in range(4))
    if _has_avc1(tmp_path):
        assert codec in ("avc1", "h264") and "fell back" not in r.stderr
    else:
        assert codec.lower() in ("mp4v", "fmp4")      # FFmpeg reads MPEG-4 Part 2 back as FMP4
        assert "no H.264 (avc1) encoder; fell back to MPEG-4 Part 2 (mp4v)" in r.stderr
    n = len(os.listdir(frames))
    assert f"--frames wrote {n} PNG frames (" in r.stderr and " MB) into " in r.stderr
