"""Open a file in headless Chromium: its DOM, a screenshot, and every request the page made (tests only).

The reports are meant to be looked at, so they are tested in a real browser.  Debian's ``chromium`` (``.ci/run`` installs it when it is
missing); with no browser the helper raises, so a test fails saying so and
never passes silently.  Name resolution is mapped to nowhere and the net log
is kept, so any request the page itself makes (``initiator`` other than the
browser's own background services, whose requests carry none) is seen even
though it cannot succeed.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

#: Where Debian's package puts the browser.
CHROMIUM = "/usr/bin/chromium"
#: The flags of a quiet, private, offline-minded headless browser.
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--host-resolver-rules=MAP * ~NOTFOUND")
#: Seconds one browser run may take.
TIMEOUT_S = 90
#: The window the screenshot is taken in (px).
WINDOW = "1200,1600"


class NoBrowser(RuntimeError):
    pass


def browser() -> str:
    path = CHROMIUM if os.access(CHROMIUM, os.X_OK) else shutil.which("chromium")
    if not path:
        raise NoBrowser(f"no headless browser: {CHROMIUM} is missing (apt-get install -y chromium; .ci/run does it)")
    return path


@dataclass(frozen=True)
class Page:
    dom: str
    screenshot: Path
    requests: list[str]      #: URLs the page (not the browser's own services) asked for, the file excepted


def _run(args: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(args, capture_output=True, text=True, timeout=TIMEOUT_S)


def page_requests(netlog: Path, own: str) -> list[str]:
    """URLs requested by the page in a Chromium net log, except the page *own* itself and data: URIs."""
    d = json.loads(netlog.read_text(encoding="utf-8"))
    start = d["constants"]["logEventTypes"]["URL_REQUEST_START_JOB"]
    out = []
    for e in d["events"]:
        p = e.get("params") or {}
        if e["type"] != start or "url" not in p:
            continue
        url = p["url"]
        if url == own or url.startswith("data:"):
            continue
        if p.get("initiator", "not an origin") == "not an origin":   # the browser's own services
            continue
        out.append(url)
    return out


def open_page(path: Path, workdir: Path) -> Page:
    exe = browser()
    url = Path(path).resolve().as_uri()
    shot = workdir / "shot.png"
    netlog = workdir / "net.json"
    profile = Path(tempfile.mkdtemp(prefix="chromium-", dir=workdir))
    common = [exe, *FLAGS, f"--user-data-dir={profile}", f"--window-size={WINDOW}"]
    dom = _run([*common, "--dump-dom", url])
    if dom.returncode != 0 or not dom.stdout.strip():
        raise NoBrowser(f"chromium --dump-dom failed ({dom.returncode}): {dom.stderr[-800:]}")
    profile2 = Path(tempfile.mkdtemp(prefix="chromium-", dir=workdir))
    common[-2] = f"--user-data-dir={profile2}"
    sc = _run([*common, f"--log-net-log={netlog}", f"--screenshot={shot}", url])
    if sc.returncode != 0 or not shot.is_file():
        raise NoBrowser(f"chromium --screenshot failed ({sc.returncode}): {sc.stderr[-800:]}")
    return Page(dom.stdout, shot, page_requests(netlog, url))


def blank(png: Path) -> bool:
    """True if the screenshot is one flat colour (nothing drawn)."""
    import cv2

    img = cv2.imread(str(png))
    return img is None or float(img.std()) < 1.0
