"""Package layout only; all metadata lives in pyproject.toml.

The grammar is kept apart from the code, in ``grammar/`` at the top of the
checkout (DESIGN §3), and is shipped inside the wheel as the data package
``somass.grammar`` so that a non-editable install finds it.
"""
from setuptools import find_packages, setup

setup(
    packages=find_packages(include=["somass", "somass.*", "sim", "sim.*"]) + ["somass.grammar", "somass.data.plans"],
    package_dir={"somass.grammar": "grammar", "somass.data.plans": "plans"},
    package_data={"somass.grammar": ["*.lark"], "somass": ["data/**/*"],
                  # the example plans, cells and shapes, so an installed somass finds them (issue 2)
                  "somass.data.plans": ["*.txt", "*.plan", "cells/*.toml", "shapes/*.shape", "**/*.txt"]},
    include_package_data=True,
)
