"""The one error of the run pipeline's front end (thesis §4.1.3: nothing moves until the plan is sound)."""
from __future__ import annotations


class RunError(ValueError):
    """Bad input to a run (no such plan, a plan that fails the check, a bad cell, shape or option).

    ``str()`` is the message to print as it is (``FILE:LINE:COL: error: …``);
    the command exits 2.  Raised before anything moves.
    """
