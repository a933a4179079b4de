"""somass analyse through click's CliRunner: the report, the picture, docs/analysis.md kept current (thesis §7)."""
import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from click.testing import CliRunner

from somass.analysis.markdown import REGENERATE, SIZE_HEADING
from somass.analysis.size import sizes, thesis_by_part
from somass.analysis.thesis import SIZE_TOTAL, SIZES
from somass.cli import cli

ROOT = Path(__file__).resolve().parents[2]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def invoke(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def test_markdown_of_the_two_plan56_plans_has_every_table():
    r = invoke("analyse", str(ROOT / "plans/plan56.txt"), str(ROOT / "plans/plan56-reach.txt"), "--markdown")
    assert r.exit_code == 0, r.output
    for heading in ("## Plan `plan56`", "## Plan `plan56-reach`", "### Hierarchy (appendix A.3)",
                    "### Connections by parameter (§7.2)", "### Dependencies through the world (§7.2)",
                    "## Levels (figure 7-5)", "## Classification (figure 7-4)",
                    "## Coupling of sensing and action (§7.3-7.5)", "## Assumptions (§7.2-7.5)",
                    "## Prior knowledge (§3.5)", "## Reuse across families (§3.6.2, §7.6)", SIZE_HEADING,
                    "## Lint of the catalogue (§7.1, §7.7)"):
        assert heading in r.output, heading
    assert "| `zpatget` | `zget` | `part-at-nominal(p)` | 17→18, 23→24, 30→31, 44→45, 51→52, 57→58 |" in r.output
    assert "| `b4.get` | `zjustz` (5, inout), `reach` (17, inout), `zget` (18, in) |" in r.output
    assert "| `reach` | `meeting`, `head-follow-hand-to`, `find-part`, `hand-approach` |" in r.output
    assert r.output.count("None: every precondition of every call is established") == 2


def test_json_carries_the_same_analysis():
    r = invoke("analyse", "plan56", "--json")
    assert r.exit_code == 0
    d = json.loads(r.output)
    (p,) = d["plans"]
    assert p["name"] == "plan56" and p["calls"] == 35 and p["missing"] == []
    assert d["levels"]["reach"] == max(d["levels"].values())
    zput = next(m for m in d["modules"] if m["name"] == "zput")
    assert zput["breaks"] == ["part-in-hand"] and zput["coupling"]["kind"] == "blind"


@pytest.mark.parametrize("suffix", ["svg", "png"])
def test_the_picture_is_written_and_valid(tmp_path, suffix):
    out = tmp_path / f"hierarchy.{suffix}"
    r = invoke("analyse", "plan56-reach", "-o", str(out), "--json")
    assert r.exit_code == 0, r.output
    data = out.read_bytes()
    if suffix == "png":
        assert data.startswith(PNG_SIGNATURE) and len(data) > 10_000
    else:
        root = ET.fromstring(data)      # well-formed XML, an <svg> document, with the modules drawn in it
        assert root.tag == "{http://www.w3.org/2000/svg}svg"
        assert len(list(root.iter())) > 100 and "hand-move-above" in data.decode()


@pytest.mark.parametrize("args,fragment", [
    (["--json", "--markdown"], "choose one of --json and --markdown"),
    (["-o", "levels.jpg"], "the picture is written as .svg or .png"),
    (["plan57"], "plan57"),
])
def test_bad_usage_exits_2_with_a_message(tmp_path, args, fragment):
    r = CliRunner().invoke(cli, ["analyse", *args])
    assert r.exit_code == 2
    assert fragment in r.output
    assert not (tmp_path / "levels.jpg").exists()


def test_a_plan_with_a_syntax_error_is_refused_located(tmp_path):
    p = tmp_path / "bad.txt"
    p.write_text("CALL sinit()\nCALL zget(b4.get\n")
    r = CliRunner().invoke(cli, ["analyse", str(p)])
    assert r.exit_code == 2 and f"{p}:2:" in r.output


def _without_sizes(md: str) -> str:
    """The sizes section's numbers change with every edit anywhere in the tree; the rest must be current."""
    head, sep, tail = md.partition(SIZE_HEADING)
    body, sep2, rest = tail.partition("\n## ")
    return head + sep + re.sub(r"\d[\d,]*", "N", body) + sep2 + rest


def test_docs_analysis_md_is_up_to_date():
    doc = (ROOT / "docs" / "analysis.md").read_text(encoding="utf-8")
    r = invoke("analyse", "--markdown")
    assert r.exit_code == 0
    assert _without_sizes(doc) == _without_sizes(r.output), f"docs/analysis.md is stale; regenerate it with: {REGENERATE}"


def test_the_thesis_sizes_add_up_and_ours_are_counted(tmp_path):
    assert sum(n for _, _, n in SIZES) == SIZE_TOTAL == 22600
    assert thesis_by_part() == {"planner": 6000, "behavioural modules": 4700, "visual routines": 9700,
                                "robot control": 2200}
    pkg = tmp_path / "pkg"
    for rel, n in (("planner/a.py", 3), ("planner/b.py", 2), ("modules/m.py", 5), ("vision/v.py", 1),
                   ("devices.py", 4), ("lang/l.py", 2), ("interpreter.py", 1), ("cli.py", 7)):
        f = pkg / rel
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text("x = 1\n" * n)
    got = {r.part: (r.files, r.lines) for r in sizes(pkg)}
    assert got["planner"] == (2, 5) and got["behavioural modules"] == (1, 5) and got["visual routines"] == (1, 1)
    assert got["robot control: device protocols"] == (1, 4) and got["plan language and interpreter"] == (2, 3)
    assert list(got.values())[-1] == (1, 7)
