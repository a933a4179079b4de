"""What went wrong in one trial: the module, its message, and the assumption it names (docs/architecture.md §7; §3.5).

A behavioural module that finds an assumption broken fails with a message
that names itself and the assumption (``zget: the part was not under the
fingers at the first snap (the jaw closed to 0.0 mm for a 30 mm cube)``).
The run's JSON summary carries that as ``error`` (``PLAN:LINE:COL: MODULE:
MESSAGE``).  A plan that ran to its end but built the wrong figure failed the
*score* (``reasons``), which names no module: its "module" is ``score``.

Grouping failures needs the assumption without the numbers of the one run:
:func:`assumption` strips every number that stands alone (``0.0 mm`` → ``# mm``),
keeping the ones inside names (``b4.get`` stays).
"""
from __future__ import annotations

import re
from dataclasses import dataclass

#: The pseudo-module of a plan that ran to its end but did not build the figure.
SCORE = "score"
#: The pseudo-module of a failure outside any module (an expression error on a plan line).
PLAN = "plan"

_NUM = re.compile(r"(?<![\w.])[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?(?![\w])")
_MODULE = re.compile(r"^([a-z][a-z0-9_-]*): (.*)$", re.DOTALL)
#: What a Python exception that escaped a module looks like once the interpreter named it.
_PYTHON = re.compile(r"^[A-Z]\w*(Error|Exception|Warning)\b")


@dataclass(frozen=True)
class Outcome:
    """One trial's verdict and, when it failed, who failed and why."""

    verified: bool
    module: str | None
    message: str | None

    @property
    def assumption(self) -> str | None:
        return assumption(self.message) if self.message is not None else None

    @property
    def crashed(self) -> bool:
        """A Python exception escaped a module (a bug, not a broken assumption)."""
        return self.message is not None and bool(_PYTHON.match(self.message))


def assumption(message: str) -> str:
    """*message* with its free-standing numbers replaced by ``#`` (the assumption, not the run)."""
    return _NUM.sub("#", message).strip()


def outcome(result: dict) -> Outcome:
    """Read a run's JSON summary (``somass run --json``).

    A plan with no target to score against (no ``parts``) counts as verified
    when it ran without error: there is nothing else to verify.
    """
    verified = bool(result.get("verified")) if result.get("parts") else bool(result.get("ok"))
    if "module" in result and result.get("error"):
        return Outcome(verified, result["module"] or PLAN, result.get("message") or result["error"])
    err = result.get("error")
    if err:
        line = result.get("failed_line")
        rest = err
        m = re.match(r"^.*?:%s:\d+: (.*)$" % re.escape(str(line)), err, re.DOTALL) if line is not None else None
        if m:
            rest = m.group(1)
        mm = _MODULE.match(rest)
        if mm:
            return Outcome(verified, mm.group(1), mm.group(2))
        return Outcome(verified, PLAN, rest)
    if verified or not result.get("parts"):
        return Outcome(verified, None, None)
    reasons = result.get("reasons") or ["the assembly is not the target figure"]
    return Outcome(False, SCORE, "; ".join(reasons))
