"""The run pipeline behind ``somass run``: prepare → execute → score, as library objects (thesis §4.1.3, §7.2).

* :func:`prepare` (``prepare.py``): resolve and check everything → a frozen :class:`PreparedRun`;
* :func:`execute` (``execute.py``): run the plan on a :class:`somass.devices.Cell` → an :class:`Execution`;
* :func:`report` (``score.py``): the session's score → a frozen :class:`RunReport`, whose
  ``to_json()`` is the ``somass run --json`` summary;
* :func:`run_prepared` and :func:`run_trial` (``pipeline.py``) put them together;
* ``text.py`` and ``progress.py`` make the lines ``somass run`` prints.

None of it prints or imports the simulator; ``somass/cli.py`` supplies the
session opener and prints.
"""
from somass.run.errors import RunError
from somass.run.execute import Execution, LineRecord, execute
from somass.run.pipeline import Progress, run_prepared, run_trial
from somass.run.prepare import PreparedRun, prepare
from somass.run.report import Event, PartScore, RunReport
from somass.run.score import report

__all__ = ["Event", "Execution", "LineRecord", "PartScore", "PreparedRun", "Progress", "RunError", "RunReport",
           "execute", "prepare", "report", "run_prepared", "run_trial"]
