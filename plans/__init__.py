"""The bundled example data: plans, figures (``shapes/``) and cells (``cells/``).

This folder ships inside the wheel as the package ``somass.data.plans``
(setup.py), so :mod:`somass.data` finds it through ``importlib.resources``
from any install and any working directory.  It holds no code.
"""
