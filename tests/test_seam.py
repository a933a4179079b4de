"""The layers hold: import-linter's contracts in pyproject.toml pass, and each of them can fail.

The contracts (docs/architecture.md §2) are the seam itself — only
``somass.cli`` imports ``sim``; ``sim`` sees nothing of ``somass`` but the
geometry, the device protocols and the nominal cell loader, which are leaves —
and the two library rules: ``somass.vision`` is an image library (no behavioural
module, no registry) and the planner imports no behavioural module.

The first test runs ``lint-imports`` on the project.  The others run it, with
the project's own contracts, on a tiny synthetic ``somass``/``sim`` pair in a
temporary folder: clean it passes, and each planted violation breaks exactly
the contract it should.
"""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parents[1]
#: The console script of the environment running the tests (never one found on PATH).
LINT_IMPORTS = Path(sys.executable).parent / "lint-imports"


def _config() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["importlinter"]


def _contract_names() -> list[str]:
    return [c["name"] for c in _config()["contracts"]]


def _lint(cwd: Path, pythonpath: Path | None = None) -> subprocess.CompletedProcess:
    assert LINT_IMPORTS.exists(), f"{LINT_IMPORTS} is missing: install the test extra (pip install -e '.[test]')"
    env = dict(os.environ)
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    return subprocess.run([str(LINT_IMPORTS), "--no-cache", "--no-logo"], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


def _verdicts(out: str) -> dict[str, str]:
    """Contract name -> KEPT or BROKEN, from lint-imports' summary (which wraps long names)."""
    flat = " ".join(out.split())
    found = {}
    for name in _contract_names():
        m = re.search(re.escape(name) + r" (KEPT|BROKEN)", flat)
        found[name] = m.group(1) if m else "missing"
    return found


def test_the_project_keeps_every_contract():
    r = _lint(ROOT)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert set(_verdicts(out).values()) == {"KEPT"}, out
    assert f"Contracts: {len(_contract_names())} kept, 0 broken." in " ".join(out.split())


def test_every_source_file_is_in_the_graph():
    """A folder without ``__init__.py`` would be left out of the graph, and so out of every contract."""
    graph = grimp.build_graph("somass", "sim", cache_dir=None)
    modules = set()
    for top in ("somass", "sim"):
        for path in (ROOT / top).rglob("*.py"):
            dotted = ".".join(path.relative_to(ROOT).with_suffix("").parts)
            modules.add(dotted.removesuffix(".__init__"))
    assert sorted(modules - set(graph.modules)) == []


# --- the contracts can fail ----------------------------------------------------

#: A synthetic project with every module the contracts name, importing as the real one may.
CLEAN = {
    "somass/__init__.py": "",
    "somass/cli.py": "import sim.world\nimport somass.modules\n",
    "somass/geometry.py": "",
    "somass/devices.py": "import somass.geometry\n",
    "somass/boundedread.py": "",
    "somass/cellfile/__init__.py": "from somass.cellfile import load\n",
    "somass/cellfile/load.py": "import somass.boundedread\nimport somass.devices\nimport somass.geometry\n",
    "somass/registry.py": "",
    "somass/modules/__init__.py": "import somass.registry\nimport somass.vision\nimport somass.devices\n",
    "somass/vision/__init__.py": "import somass.geometry\n",
    "somass/planner/__init__.py": "import somass.geometry\nimport somass.cellfile\n",
    "somass/lang.py": "import somass.registry\n",
    "somass/interpreter.py": "",
    "sim/__init__.py": "",
    "sim/world.py": "import somass.geometry\nimport somass.devices\n",
    "sim/cell.py": "from somass.cellfile.load import x\n",
}

#: Planted violations: (the contract's position in pyproject.toml, a file to add to CLEAN or replace in it).
PLANTED = [
    (0, "somass/run.py", "import sim.world\n"),                  # only the CLI imports sim
    (0, "somass/vision/render.py", "from sim import world\n"),
    (1, "sim/score.py", "import somass.lang\n"),                 # sim imports only the seam's modules
    (1, "sim/rig.py", "from somass.modules import reach\n"),
    (2, "somass/geometry.py", "import somass.interpreter\n"),    # the seam's modules are leaves
    (2, "somass/cellfile/load.py", "import somass.interpreter\n"),
    (3, "somass/vision/ground.py", "import somass.registry\n"),  # vision is an image library
    (3, "somass/vision/find.py", "from somass.modules import x\n"),
    (4, "somass/planner/plan.py", "import somass.modules\n"),     # the planner imports no module
]


def _as_toml(config: dict) -> str:
    """The project's ``[tool.importlinter]`` again, as TOML (strings and lists of strings only)."""
    def table(d: dict) -> list[str]:
        return [f"{k} = {json.dumps(v)}" for k, v in d.items() if k != "contracts"]

    out = ["[tool.importlinter]", *table(config)]
    for contract in config["contracts"]:
        out += ["", "[[tool.importlinter.contracts]]", *table(contract)]
    return "\n".join(out) + "\n"


def _synthetic(tmp_path: Path, extra: tuple[str, str] | None = None) -> Path:
    files = dict(CLEAN)
    if extra is not None:
        files[extra[0]] = extra[1]
    for rel, text in files.items():
        path = tmp_path / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    (tmp_path / "pyproject.toml").write_text(_as_toml(_config()), encoding="utf-8")
    return tmp_path


def test_every_contract_has_a_planted_violation():
    assert sorted({i for i, _, _ in PLANTED}) == list(range(len(_contract_names())))


def test_the_synthetic_project_keeps_every_contract(tmp_path):
    root = _synthetic(tmp_path)
    r = _lint(root, pythonpath=root)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert f"Analyzed {len(CLEAN)} files" in out, out   # the synthetic tree, not the installed project


@pytest.mark.parametrize("index,rel,text", PLANTED, ids=[p[1] for p in PLANTED])
def test_a_planted_violation_breaks_its_contract(tmp_path, index, rel, text):
    root = _synthetic(tmp_path, (rel, text))
    r = _lint(root, pythonpath=root)
    out = r.stdout + r.stderr
    assert r.returncode == 1, out
    names = _contract_names()
    want = {n: ("BROKEN" if i == index else "KEPT") for i, n in enumerate(names)}
    assert _verdicts(out) == want, out
