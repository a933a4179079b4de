"""The installed-wheel smoke test: somass as a user gets it, run from a folder that is not the checkout.

The rest of the suite runs from the checkout, where the bundled data also
sits beside the source; this test builds a wheel, installs it into a fresh
virtual environment (the dependencies are the ones this test runs with: the
running environment's site-packages are put on the new one's path by a
``.pth`` file, since ``--system-site-packages`` would only see the base
interpreter's, which need not have them; the wheel itself is installed with
``--no-deps --no-index``), and runs the commands the
project is known by from an empty folder holding a decoy ``plans/`` whose
default cell is broken: a command that looked beside its source or in
``./plans`` would fail.
"""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: How many plans the wheel bundles: every plan in the checkout's plans/ (somass check with no path checks them all).
BUNDLED_PLANS = len([p for p in (ROOT / "plans").iterdir() if p.suffix in (".txt", ".plan", ".v2")])

#: What a wheel is built from (a copy, so the build leaves nothing in the shared checkout).
SOURCES = ("setup.py", "pyproject.toml", "README.md", "somass", "sim", "grammar", "plans")

#: Seconds one command may take (the reach chair on the reach cell is the slowest, ≈ 10 s alone).
COMMAND_TIMEOUT = 600


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(somass executable, empty working folder with a decoy plans/, the venv's root)."""
    base = tmp_path_factory.mktemp("wheel")
    src = base / "src"
    src.mkdir()
    for name in SOURCES:
        p = ROOT / name
        if p.is_dir():
            shutil.copytree(p, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
        else:
            shutil.copy2(p, src / name)
    dist = base / "dist"
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", "-w", str(dist), "-q"],
                           capture_output=True, text=True, timeout=COMMAND_TIMEOUT)
    assert build.returncode == 0, build.stdout + build.stderr
    (wheel,) = dist.glob("somass-*.whl")
    env = base / "venv"
    venv.EnvBuilder(with_pip=True).create(env)
    py = env / "bin" / "python"
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    here = sysconfig.get_paths()
    # Appended after the new venv's own site-packages, so the installed wheel's somass wins; an
    # editable install's hook in the running environment is not run from a path a .pth adds.
    Path(site, "_running_env_deps.pth").write_text("\n".join(sorted({here["purelib"], here["platlib"]})) + "\n")
    inst = subprocess.run([str(py), "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)],
                          capture_output=True, text=True, timeout=COMMAND_TIMEOUT)
    assert inst.returncode == 0, inst.stdout + inst.stderr
    work = base / "empty"
    (work / "plans" / "cells").mkdir(parents=True)
    (work / "plans" / "cells" / "default.toml").write_text("decoy = [this is not a cell\n")
    (work / "plans" / "chair.txt").write_text("CALL no_such_module()\n")
    (work / "plans" / "my.txt").write_text("CALL sinit()\n")
    return env / "bin" / "somass", work, env


def somass(installed, *args):
    exe, work, _ = installed
    return subprocess.run([str(exe), *map(str, args)], cwd=work, capture_output=True, text=True,
                          timeout=COMMAND_TIMEOUT)


def test_the_bundled_data_comes_from_the_installed_package(installed):
    _, _, env = installed
    r = somass(installed, "data", "--json")
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout)
    assert Path(got["root"]).resolve().is_relative_to(env.resolve()), got["root"]
    names = {(i["kind"], i["name"]) for i in got["items"]}
    assert {("plan", "chair"), ("plan", "plan56"), ("shape", "chair"), ("cell", "default"), ("cell", "reach")} <= names
    text = somass(installed, "data")
    assert text.returncode == 0 and "default.toml" in text.stdout


@pytest.mark.parametrize("args, code, words", [
    (["run", "chair", "--seed", "3"], 0, "verified: the assembly is the target figure (7 parts in place)"),
    (["run", "plan56.txt", "--seed", "2"], 0, "verified: the assembly is the target figure"),
    (["run", "chair", "--cell", "reach", "--seed", "4"], 0, "verified: the assembly is the target figure"),
    (["solve", "chair", "--count"], 0, "chair: 130 unique, 260 labelled solutions"),
    (["solve", "plans/shapes/cube.shape", "--count"], 0, "cube: 240 unique, 11520 labelled solutions"),
    (["check"], 0, f"{BUNDLED_PLANS} plan(s) checked: 0 with problems"),
    (["render", "-o", "r.png"], 0, "wrote r.png (512x512"),
    (["render", "--cell", "reach", "-o", "r2.png"], 0, "wrote r2.png (512x512"),
    (["experiment", "reach-accuracy", "-n", "1"], None, "reach"),
    (["solve", "chiar", "--count"], 2, "did you mean 'chair'?"),
    (["run", "plans/my.txt"], 0, "done: the plan ran without error"),     # the user's own plans/, named
    (["check", "plans/chair.txt"], 1, "plans/chair.txt:1:"),               # a file named is that file
])
def test_a_command_works_from_an_empty_folder(installed, args, code, words):
    r = somass(installed, *args)
    out = r.stdout + r.stderr
    assert "Traceback" not in out, out[-3000:]
    if code is None:   # the experiment's verdict is its own; it must run and print its table
        assert r.returncode in (0, 1) and "thesis" in out, out[-3000:]
    else:
        assert r.returncode == code, out[-3000:]
    assert words in out, out[-3000:]


def test_plan_then_run_the_plan_from_an_empty_folder(installed):
    _, work, _ = installed
    r = somass(installed, "plan", "chair", "-o", "c.txt")
    assert r.returncode == 0, r.stderr
    assert (work / "c.txt").read_text().count("; somass-target:") == 1
    r = somass(installed, "run", "c.txt", "--seed", "3", "--json")
    assert r.returncode == 0, (r.stdout + r.stderr)[-3000:]
    assert json.loads(r.stdout.strip().splitlines()[-1])["verified"] is True
