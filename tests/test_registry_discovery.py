"""Module families are discovered, a broken one fails loudly, and sub-calls go through the context (§3.5).

The registry walks ``somass.modules`` (no hand-kept list of families); a
family that raises on import is named by the catalogue and ``somass check``.
A module calls another with ``ctx.call``: only what its ``uses`` declares,
and the call is recorded inside the caller's trace record with its own
simulated and wall time; each finished record streams to the sink.
"""
import subprocess
import sys
import textwrap

import pytest
from click.testing import CliRunner

from somass import registry as registry_mod
from somass.cli import cli
from somass.context import Context
from somass.devices import Cell
from somass.interpreter import Interpreter, PlanFailure
from somass.lang.parser import parse
from somass.registry import FamilyImportError, Registry, UndeclaredCall, behaviour, discover


def _plant(root, files: dict[str, str]) -> None:
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text), encoding="utf-8")


GOOD = """
    from somass.registry import behaviour

    @behaviour("planted-good", objective="A planted module.", section="test", failures=("never",))
    def planted_good(ctx):
        return 1
"""


@pytest.fixture
def planted(tmp_path, monkeypatch):
    """A package of families on sys.path, added to the discovery roots; the default registry is forgotten."""
    def make(name: str, files: dict[str, str]) -> str:
        _plant(tmp_path / name, {"__init__.py": "", **files})
        monkeypatch.syspath_prepend(str(tmp_path))
        monkeypatch.setattr(registry_mod, "ROOTS", ("somass.modules", name))
        registry_mod.reset_default_registry()
        return name
    yield make
    for mod in [m for m in sys.modules if m.startswith("planted")]:
        del sys.modules[mod]
    registry_mod.reset_default_registry()


def test_a_family_added_as_a_file_is_discovered(planted):
    root = planted("planted_ok", {"extra.py": GOOD, "sub/__init__.py": "", "sub/deeper.py":
                                  GOOD.replace("planted-good", "planted-deep").replace("planted_good", "planted_deep")})
    reg = discover((root,))
    assert [s.name for s in reg] == ["planted-deep", "planted-good"]
    assert reg.spec("planted-good").family == "extra"
    assert "planted-good" in registry_mod.default_registry() and "reach" in registry_mod.default_registry()


@pytest.mark.parametrize("files, family", [
    ({"bad.py": "raise RuntimeError('boom at import')\n"}, "planted_bad.bad"),
    ({"broken/__init__.py": "raise RuntimeError('boom at import')\n"}, "planted_bad.broken"),
    ({"typo.py": "from somass.registry import no_such_name\n"}, "planted_bad.typo"),
])
def test_a_family_that_raises_on_import_fails_loudly(planted, files, family):
    root = planted("planted_bad", {"fine.py": GOOD, **files})
    with pytest.raises(FamilyImportError) as ei:
        discover((root,))
    assert ei.value.family == family and f"module family {family} failed to import" in str(ei.value)
    with pytest.raises(FamilyImportError):      # not cached: it fails again, every time
        registry_mod.default_registry()
    with pytest.raises(FamilyImportError):
        registry_mod.default_registry()


@pytest.mark.parametrize("args", [["modules"], ["modules", "--json"], ["check", "plans/plan56.txt"]])
def test_the_catalogue_and_check_name_the_broken_family(planted, args):
    planted("planted_cli", {"bad.py": "raise RuntimeError('boom at import')\n"})
    r = CliRunner().invoke(cli, args)
    assert r.exit_code == 2, r.output
    assert "module family planted_cli.bad failed to import: RuntimeError: boom at import" in r.output
    assert "Traceback" not in r.output


def test_nothing_registers_at_import_of_the_registry():
    out = subprocess.run([sys.executable, "-c", "import sys, somass.registry as r; "
                          "print(r._DEFAULT is None, any(m.startswith('somass.modules') for m in sys.modules))"],
                         capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "False"]


def test_declaring_a_module_registers_it_nowhere():
    reg = Registry()
    fn = behaviour("lonely", objective="declared only")(lambda ctx: None)
    assert fn.spec.name == "lonely" and len(reg) == 0


# --- sub-calls through the context ------------------------------------------------
class Clock:
    def __init__(self):
        self.now = 0.0

    def sleep(self, dt):
        self.now += dt


def _registry(log):
    reg = Registry()

    @behaviour("leaf", objective="sleep 1 s", registry=reg, level="ground")
    def leaf(ctx, dt=1.0):
        ctx.cell.clock.sleep(dt)
        return dt

    @behaviour("middle", objective="call leaf twice", registry=reg, uses=("leaf",), level="ground")
    def middle(ctx):
        return ctx.call("leaf", 1.0) + ctx.call("leaf", 2.0)

    @behaviour("top", objective="call middle", registry=reg, uses=("middle",))
    def top(ctx):
        log.append("top")
        return ctx.call("middle")

    @behaviour("sneaky", objective="call leaf without declaring it", registry=reg, uses=("middle",))
    def sneaky(ctx):
        return ctx.call("leaf")

    @behaviour("swallow", objective="call leaf undeclared, catching ModuleFailure", registry=reg)
    def swallow(ctx):
        from somass.registry import ModuleFailure
        try:
            ctx.call("leaf")
        except ModuleFailure:
            return "carried on"

    @behaviour("second", objective="see that the sink has the first record already", registry=reg)
    def second(ctx):
        log.append(len(ctx.sink_seen))

    return reg


def _interpreter(log, **kw):
    ctx = Context(Cell(clock=Clock(), hand=object(), gripper=object()))
    ctx.sink_seen = []
    return Interpreter(ctx, registry=_registry(log), **kw), ctx


def test_sub_calls_are_nested_in_the_trace_with_their_own_times():
    it, _ = _interpreter([])
    it.run(parse("CALL top()\n", "p.txt"))
    (rec,) = it.trace
    assert rec.module == "top" and rec.result == 3.0 and (rec.sim_time, rec.sim_end) == (0.0, 3.0)
    (mid,) = rec.calls
    assert mid.module == "middle" and mid.line == 1 and (mid.sim_time, mid.sim_end) == (0.0, 3.0)
    assert [(c.module, c.args, c.result, c.sim_time, c.sim_end) for c in mid.calls] == [
        ("leaf", [1.0], 1.0, 0.0, 1.0), ("leaf", [2.0], 2.0, 1.0, 3.0)]
    assert all(c.wall_time is not None and c.wall_time >= 0.0 for c in (rec, mid, *mid.calls))
    d = rec.as_dict()
    assert d["calls"][0]["calls"][1]["module"] == "leaf" and "wall_time" in d


@pytest.mark.parametrize("plan", ["CALL sneaky()\n", "CALL swallow()\n"])
def test_an_undeclared_sub_call_is_an_error_naming_both(plan):
    it, _ = _interpreter([])
    with pytest.raises(PlanFailure) as ei:
        it.run(parse(plan, "p.txt"))
    caller = plan.split()[1].split("(")[0]
    assert f"{caller}: calls 'leaf', which its specification does not declare in uses" in str(ei.value)
    assert isinstance(ei.value.__cause__, UndeclaredCall)


def test_a_direct_call_outside_the_interpreter_checks_the_modules_below():
    ctx = Context(Cell(clock=Clock(), hand=object(), gripper=object()))
    reg = _registry([])
    from somass.interpreter import Dispatcher
    ctx.calls = Dispatcher(reg, lambda: None, keep=False)
    assert ctx.call("middle") == 3.0 and ctx.calls.records == []
    with pytest.raises(UndeclaredCall, match="sneaky: calls 'leaf'"):
        ctx.call("sneaky")


def test_each_record_reaches_the_sink_as_it_is_produced():
    got = []
    it, ctx = _interpreter([], sink=lambda r: (got.append(r.module), ctx.sink_seen.append(r)))
    it.run(parse("CALL top()\nCALL second()\nCALL top()\n", "p.txt"))
    assert got == ["top", "second", "top"] and [r.module for r in it.trace] == got
    assert it.trace[1].result is None
    it2, ctx2 = _interpreter([], sink=lambda r: ctx2.sink_seen.append(r), keep_trace=False)
    it2.run(parse("CALL top()\nCALL top()\n", "p.txt"))
    assert it2.trace == [] and [r.module for r in ctx2.sink_seen] == ["top", "top"]
    assert ctx2.sink_seen[0].calls[0].module == "middle"


def test_a_module_sees_the_sink_filled_before_it_runs():
    log = []
    it, ctx = _interpreter(log, sink=lambda r: ctx.sink_seen.append(r))
    it.run(parse("CALL top()\nCALL second()\n", "p.txt"))
    assert log == ["top", 1]
