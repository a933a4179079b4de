"""somass check and somass modules, through click's CliRunner, plus one subprocess smoke test."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass.cli import cli
from somass.lang import catalogue
from somass.registry import default_registry

ROOT = Path(__file__).resolve().parents[2]
PLAN56 = ROOT / "plans" / "plan56.txt"


def invoke(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def test_plan56_checks_clean():
    r = invoke("check", str(PLAN56))
    assert r.exit_code == 0, r.output
    assert "plan56.txt: ok" in r.output


@pytest.mark.parametrize("src,line,col,fragment", [
    ("CALL sinit()\nCALL zget(b4.get:RZ(0)\n", 2, 23, "missing ')'"),
    ("CALL sinit()\n  CALL zgett(b4.get)\n", 2, 8, "did you mean 'zget'?"),
    ("CALL zpcalc(centre, b4.put, 1, 2)\n", 1, 1, "'zpcalc' takes 7 arguments"),
    ("CALL sinit()\nCALL zget(b8.get:RZ(0))\n", 2, 11, "undefined name 'b8.get'"),
])
def test_problems_exit_1_and_name_line_and_column(tmp_path, src, line, col, fragment):
    p = tmp_path / "bad.txt"
    p.write_text(src)
    r = invoke("check", str(p))
    assert r.exit_code == 1
    first = r.output.splitlines()[0]
    assert first.startswith(f"{p}:{line}:{col}: error: ")
    assert fragment in first
    assert "^" in r.output.splitlines()[2]


@pytest.mark.parametrize("data", [b"", b"\x00\x01binary", b"\xff\xfe\xfd", b"x = " + b"(" * 1000 + b"1" + b")" * 1000])
def test_unusable_input_is_a_message_not_a_traceback(tmp_path, data):
    p = tmp_path / "odd.txt"
    p.write_bytes(data)
    r = invoke("check", str(p))
    assert r.exit_code == 1
    assert "Traceback" not in r.output and ": error: " in r.output


def test_usage_errors_exit_2(tmp_path):
    assert invoke("check", str(tmp_path / "missing.txt")).exit_code == 2
    assert invoke("check", "--cell", str(tmp_path / "nocell.toml"), str(PLAN56)).exit_code == 2
    assert invoke("check", "--nonsense").exit_code == 2
    assert invoke("modules", "--json", "--markdown").exit_code == 2


def test_no_argument_checks_every_plan_under_plans(monkeypatch):
    monkeypatch.chdir(ROOT)
    r = invoke("check")
    assert r.exit_code == 0, r.output
    assert "plans/plan56.txt: ok" in r.output and "plans/plan56-reach.txt: ok" in r.output


def test_directory_and_json(tmp_path):
    shutil.copy(PLAN56, tmp_path / "a.txt")
    (tmp_path / "b.txt").write_text("CALL zgett()\n")
    r = invoke("check", "--json", str(tmp_path))
    assert r.exit_code == 1
    data = json.loads(r.output)
    assert data["problems"] == 1
    [bad] = [p for p in data["plans"] if p["diagnostics"]]
    assert bad["path"].endswith("b.txt") and bad["diagnostics"][0]["line"] == 1


def test_modules_lists_the_nine_specs():
    r = invoke("modules")
    assert r.exit_code == 0
    for name in ["sinit", "zjustz", "zpcalc", "zpatget", "zget", "zpick", "zmanip", "zput", "reach"]:
        assert f"\n{name}(" in r.output
    assert "uses:     meeting" in r.output


def test_modules_json_has_used_by():
    data = json.loads(invoke("modules", "--json").output)
    by = {m["name"]: m for m in data["modules"]}
    assert {"sinit", "reach", "zpcalc"} <= set(by)
    assert by["zpcalc"]["params"][1] == {"name": "loc", "kind": "transform", "mode": "out",
                                        "doc": by["zpcalc"]["params"][1]["doc"]}
    for m in data["modules"]:
        for u in m["uses"]:
            if u in by:
                assert m["name"] in by[u]["used_by"]


def test_docs_modules_md_is_up_to_date():
    doc = (ROOT / "docs" / "modules.md").read_text(encoding="utf-8")
    assert doc == catalogue.markdown(default_registry()), \
        f"docs/modules.md is stale; regenerate it with: {catalogue.REGENERATE}"


def test_installed_somass_runs_from_another_folder(tmp_path):
    """Smoke test of the installed console script (or python -m somass) outside the checkout."""
    shutil.copy(PLAN56, tmp_path / "plan56.txt")
    exe = shutil.which("somass")
    cmd = [exe] if exe else [sys.executable, "-m", "somass"]
    r = subprocess.run(cmd + ["check", "plan56.txt"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "plan56.txt: ok" in r.stdout
    r = subprocess.run(cmd + ["check"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr  # the bundled plans/ is found
