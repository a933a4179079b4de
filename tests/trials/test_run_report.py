"""somass run --report: the run's page in headless Chromium, and a report that leaves the run as it was.

The keyframes are taken by observers with their own noise streams
(sim/keyframes.py), so a run with ``--report`` prints the same JSON as the
run without it; the vision plan (sinit and one reach on the reach cell)
shows the module's own camera and the nested sub-calls of ``reach``.
"""
from __future__ import annotations

import json
import re

import pytest
from click.testing import CliRunner

from somass.cli import cli
from .browser import blank, open_page
from .test_reports_browser import EXTERNAL

REACH_PLAN = "CALL sinit()\nCALL reach(b4.get)\n"


def _run(*args):
    r = CliRunner().invoke(cli, ["run", *args, "--json"], catch_exceptions=False)
    return r, json.loads(r.stdout.strip().splitlines()[-1])


def _same(a: dict, b: dict) -> bool:
    return {k: v for k, v in a.items() if k != "wall_time_s"} == {k: v for k, v in b.items() if k != "wall_time_s"}


@pytest.fixture(scope="module")
def reach_report(tmp_path_factory):
    d = tmp_path_factory.mktemp("runreport")
    plan = d / "reach-b4.txt"
    plan.write_text(REACH_PLAN, encoding="utf-8")
    html = d / "run.html"
    r, with_report = _run(str(plan), "--cell", "reach", "--seed", "1000", "--report", str(html))
    assert r.exit_code == 0 and f"wrote {html}" in r.stdout
    _, without = _run(str(plan), "--cell", "reach", "--seed", "1000")
    return d, html, with_report, without


def test_a_report_does_not_change_the_run(reach_report):
    _, _, with_report, without = reach_report
    assert _same(with_report, without)


def test_run_report_in_chromium(reach_report):
    d, html, rep, _ = reach_report
    assert not EXTERNAL.search(html.read_text(encoding="utf-8"))
    page = open_page(html, d)
    assert "done: the plan ran without error" in page.dom
    # the timeline: reach with its sub-calls nested under it (hand-approach inside reach)
    assert re.search(r"line 2\s+reach \(\d+ sub-calls\)</summary>", page.dom)
    assert re.search(r"line 2\s+hand-approach", page.dom)
    # a keyframe before each line and one at the end: overview always, the RTX camera once it has looked
    groups = re.findall(r'<div class="keyframe-line">(.*?)</div></div>', page.dom, re.DOTALL)
    assert len(groups) == 1 + rep["lines_executed"] + 1
    assert len(re.findall(r'<img class="keyframe"', groups[-1])) == 2
    assert re.search(r'<img class="plot"[^>]*src="data:image/png;base64,', page.dom)
    assert not blank(page.screenshot)
    assert page.requests == []


def test_the_chair_report_has_the_verdict_and_the_parts(tmp_path):
    html = tmp_path / "chair.html"
    r, rep = _run("chair", "--seed", "3", "--report", str(html))
    assert r.exit_code == 0 and rep["verified"]
    text = html.read_text(encoding="utf-8")
    assert "verified: the assembly is the target figure (7 parts in place)" in text
    assert len(re.findall(r'<tr class="parts-row">', text)) == 7


def test_report_into_a_missing_folder_is_bad_input(tmp_path):
    r = CliRunner().invoke(cli, ["run", "chair", "--report", str(tmp_path / "no" / "r.html")])
    assert r.exit_code == 2 and "no such directory" in r.stderr
