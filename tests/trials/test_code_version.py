"""The version a series is keyed by changes with the code, so a resumed ``--db`` never mixes two codes' outcomes."""
from __future__ import annotations

from pathlib import Path

import pytest

from somass.trials.spec import code_hash, project_version


def _tree(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root


BASE = {"somass/a.py": "x = 1\n", "somass/lang/g.lark": "start: X\n", "sim/b.py": "y = 2\n"}


@pytest.mark.parametrize("change, differs", [
    ({}, False),                                          # the same code: the same hash
    ({"somass/a.py": "x = 2\n"}, True),                   # a module edited
    ({"sim/b.py": "y = 3\n"}, True),                      # the simulated cell edited
    ({"somass/lang/g.lark": "start: Y\n"}, True),         # the grammar edited
    ({"somass/new.py": ""}, True),                        # a file added
    ({"somass/__pycache__/a.cpython-312.pyc": "junk"}, False),  # byte code is not code
    ({"somass/notes.md": "words"}, False),                # neither are documents
    ({"other/c.py": "z = 1\n"}, False),                   # nor packages a trial does not run
])
def test_code_hash_follows_the_code(tmp_path, change, differs):
    before = code_hash(_tree(tmp_path / "a", BASE))
    after = code_hash(_tree(tmp_path / "b", {**BASE, **change}))
    assert (before != after) is differs


def test_a_file_moved_is_a_change(tmp_path):
    moved = {"somass/b.py" if k == "somass/a.py" else k: v for k, v in BASE.items()}
    assert code_hash(_tree(tmp_path / "a", BASE)) != code_hash(_tree(tmp_path / "b", moved))


def test_the_project_version_carries_this_code_hash():
    root = Path(__file__).resolve().parents[2]
    number, _, code = project_version().partition("+code.")
    assert number and code == code_hash(root) and len(code) == 16
