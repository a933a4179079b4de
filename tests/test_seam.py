"""The seam (DESIGN §2, rule 1): nothing under somass/ but somass/cli.py imports sim."""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCES = sorted(p for p in (ROOT / "somass").rglob("*.py") if p.name != "cli.py" or p.parent.name != "somass")


def _imports_sim(path: Path) -> list[int]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            lines += [node.lineno for a in node.names if a.name == "sim" or a.name.startswith("sim.")]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module == "sim" or node.module.startswith("sim."):
                lines.append(node.lineno)
    return lines


def test_there_are_sources_to_scan():
    assert any(p.name == "registry.py" for p in SOURCES)


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_sim_import_outside_cli(path):
    assert _imports_sim(path) == [], f"{path} imports sim"


def test_detector_catches_an_import(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("import os\nfrom sim.world import World\n")
    assert _imports_sim(bad) == [2]
