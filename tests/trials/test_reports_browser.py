"""The HTML reports, opened in headless Chromium: the DOM holds the verdict, the taxonomy and a plot per image,
the screenshot is not blank, and the page asks the network for nothing.

No browser is a failure with the reason (``.ci/run`` installs Debian's chromium), never a skip.
"""
from __future__ import annotations

import re

import pytest
from click.testing import CliRunner

from somass.cli import cli
from .browser import blank, open_page

#: src= or href= pointing anywhere but into the page (an external resource the page would load).
EXTERNAL = re.compile(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//""", re.IGNORECASE)


def _trials(*args):
    r = CliRunner().invoke(cli, ["trials", *args], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    return r


@pytest.fixture(scope="module")
def trials_report(tmp_path_factory):
    d = tmp_path_factory.mktemp("report")
    db = d / "t.sqlite"
    _trials("chair", "--seeds", "0:1", "--workers", "1", "--db", str(db))
    _trials("chair", "--seeds", "0:1", "--workers", "1", "--fault", "grip-slip:1", "--db", str(db))
    html = d / "report.html"
    r = CliRunner().invoke(cli, ["trials", "report", str(db), "--html", str(html)], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    return d, html


def test_trials_report_in_chromium(trials_report):
    d, html = trials_report
    text = html.read_text(encoding="utf-8")
    assert not EXTERNAL.search(text)
    page = open_page(html, d)
    assert "verified 1 of 1" in page.dom and "verified 0 of 1" in page.dom
    rows = re.findall(r'<tr class="taxonomy-row">(.*?)</tr>', page.dom, re.DOTALL)
    assert len(rows) == 1 and "zget" in rows[0] and "slipped out of the fingers" in rows[0]
    assert re.search(r'<tr class="failed-row">.*somass run chair --seed 0 --fault grip-slip:1', page.dom, re.DOTALL)
    # one rate plot, then a part-error plot and a sim-time histogram per series
    imgs = re.findall(r'<img class="plot"[^>]*src="data:image/png;base64,', page.dom)
    assert len(imgs) == 1 + 2 * 2
    assert not blank(page.screenshot)
    assert page.requests == []


def test_the_network_check_can_fail(tmp_path):
    bad = tmp_path / "bad.html"
    bad.write_text('<!DOCTYPE html><html><body><p>x</p><img src="http://example.invalid/x.png"></body></html>')
    page = open_page(bad, tmp_path)
    assert any("example.invalid" in u for u in page.requests)
    assert EXTERNAL.search(bad.read_text())
