"""Property tests: whatever a user feeds a door, the answer is a located error or a result (docs/limits.md).

"Never an uncaught exception, always FILE:LINE:COL and exit 1 or 2": the
checker, the shape loader, the target header and the front end of ``somass
run`` (check, then the interpreter under stub modules, no cell) each get a
few hundred random inputs from ``tests/fuzz_inputs.py`` (seeded through
hypothesis, so a failure shrinks and replays).  Sized to run in well under a
minute; ``tests/benchmarks/fuzz.py --n N`` runs the long campaigns.
"""
import sys
from pathlib import Path

from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fuzz_inputs as F  # noqa: E402

from somass.cli import cli  # noqa: E402

SETTINGS = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow],
                    derandomize=True)
RANDOMS = st.randoms(use_true_random=False)


@SETTINGS
@given(RANDOMS)
def test_checker_never_raises_and_always_locates(r):
    assert F.run_check(F.random_plan(r)) in ("clean", "diagnostics")


@SETTINGS
@given(RANDOMS)
def test_run_front_end_under_stub_modules(r):
    assert F.run_plan_stubbed(F.random_plan(r)) in ("diagnostics", "clean-ran", "clean-failed")


@SETTINGS
@given(RANDOMS)
def test_shape_loader(r):
    assert F.run_shape(F.random_shape(r)) in ("ok", "shape-error")


@SETTINGS
@given(st.text(alphabet="#.\n ;name:x\t", max_size=400))
def test_shape_loader_on_any_text(text):
    assert F.run_shape(text) in ("ok", "shape-error")


@SETTINGS
@given(RANDOMS)
def test_target_header(r):
    assert F.run_header(F.random_header(r)) in ("ok", "header-error", "scorer-refused")


@SETTINGS
@given(st.text(alphabet='{}[]",:0123456789.eE-+ NaINfity"figurecb', max_size=200))
def test_target_header_on_any_text(text):
    assert F.run_header(text) in ("ok", "header-error", "scorer-refused")


@settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(RANDOMS)
def test_cli_check_exit_codes(r):
    """Through the command line: exit 0 or 1, and every problem line is FILE:LINE:COL: error:."""
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "f.txt"
        p.write_bytes(F.random_plan(r))
        res = CliRunner().invoke(cli, ["check", "-q", str(p)])
    assert res.exception is None or isinstance(res.exception, SystemExit), res.exception
    assert res.exit_code in (0, 1), res.output
    if res.exit_code == 1:
        assert res.output.startswith(f"{p}:") and ": error: " in res.output.splitlines()[0]
