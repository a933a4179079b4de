"""Package layout only; all metadata lives in pyproject.toml.

The grammar is kept apart from the code, in ``grammar/`` at the top of the
checkout (DESIGN §3), and is shipped inside the wheel as the data package
``somass.grammar`` so that a non-editable install finds it.
"""
from setuptools import find_packages, setup

setup(
    packages=find_packages(include=["somass", "somass.*", "sim", "sim.*"]) + ["somass.grammar"],
    package_dir={"somass.grammar": "grammar"},
    package_data={"somass.grammar": ["*.lark"], "somass": ["data/**/*"]},
    include_package_data=True,
)
