"""Package layout only; all metadata lives in pyproject.toml.

The grammar is kept apart from the code, in ``grammar/`` at the top of the
checkout (docs/architecture.md §3), and is shipped inside the wheel as the data package
``somass.grammar`` so that a non-editable install finds it.  The bundled
plans, figures and cells (``plans/``) ship the same way, as
``somass.data.plans``; ``somass/data/__init__.py`` finds them there.
"""
from setuptools import find_packages, setup

setup(
    packages=find_packages(include=["somass", "somass.*", "sim", "sim.*"]) + ["somass.grammar", "somass.data.plans"],
    package_dir={"somass.grammar": "grammar", "somass.data.plans": "plans"},
    package_data={"somass.grammar": ["*.lark"],
                  # the bundled plans, their index, cells and shapes: somass.data finds them here, always
                  "somass.data.plans": ["*.txt", "*.plan", "*.v2", "index.toml", "cells/*.toml",
                                        "shapes/*.shape"]},
    include_package_data=True,
)
