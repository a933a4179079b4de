"""The interpreter: by-reference parameters, the trace, line reports, stopping at the first failure."""
import json

import pytest

from somass.context import Context
from somass.devices import Cell
from somass.interpreter import Interpreter, PlanFailure
from somass.lang.parser import parse
from somass.geometry import Transform
from somass.registry import ModuleFailure, NotImplementedYet, Registry, behaviour, default_registry, param


class Clock:
    def __init__(self):
        self.now = 0.0

    def sleep(self, dt):
        self.now += dt


def make_registry():
    reg = Registry()
    calls = []

    @behaviour("setloc", objective="define a location", registry=reg,
               params=(param("base", "transform"), param("out", "transform", "out"), param("dx", "real")))
    def setloc(ctx, base, out, dx):
        ctx.cell.clock.sleep(1.5)
        out.set(base @ Transform.trans(dx, 0, 0))
        calls.append(("setloc", dx))

    @behaviour("bump", objective="move a location by 1 mm in x", registry=reg,
               params=(param("p", "transform", "inout"),))
    def bump(ctx, p):
        p.set(p.get().shift(1, 0, 0))
        calls.append(("bump",))
        return {"moved": 1.0}

    @behaviour("look", objective="read a location", registry=reg, params=(param("p", "transform"),))
    def look(ctx, p):
        calls.append(("look", p.position))

    @behaviour("boom", objective="fail", registry=reg, params=(param("n", "real"),))
    def boom(ctx, n):
        raise ModuleFailure("find-part", "no part below the hand in 3 tries")

    @behaviour("crash", objective="a bug", registry=reg)
    def crash(ctx):
        return 1 / 0

    return reg, calls


def ctx():
    return Context(Cell(clock=Clock(), hand=object(), gripper=object(),
                        locations={"centre": Transform.trans(0, 300, 0)}, constants={"gap": 2.0}))


def run(src, **kw):
    reg, calls = make_registry()
    lines = []
    it = Interpreter(ctx(), registry=reg, on_line=lambda s, t: lines.append((s.span.line, t)), **kw)
    it.run(parse(src, "p.txt"))
    return it, calls, lines


def test_out_parameter_defines_the_variable_and_inout_updates_it():
    it, calls, _ = run("CALL setloc(centre, b4.put, 10)\nCALL bump(b4.put)\nCALL look(b4.put:RZ(0))")
    assert it.vars["b4.put"].position == (11.0, 300.0, 0.0)
    assert calls == [("setloc", 10.0), ("bump",), ("look", (11.0, 300.0, 0.0))]


def test_trace_records_module_args_result_and_time():
    it, _, _ = run("CALL setloc(centre, p, 2*gap)\nCALL bump(p)")
    t = [r.as_dict() for r in it.trace]
    json.dumps(t)  # JSON-able
    assert [r["module"] for r in t] == ["setloc", "bump"]
    assert t[0]["line"] == 1 and t[0]["sim_time"] == 0.0 and t[0]["sim_end"] == 1.5 and t[1]["sim_time"] == 1.5
    assert t[0]["args"][0]["xyzyaw"] == [0.0, 300.0, 0.0, 0.0]
    assert t[0]["args"][1] == {"ref": "p", "value": None}
    assert t[0]["args"][2] == 4.0
    assert t[0]["written"]["p"]["xyzyaw"] == [4.0, 300.0, 0.0, 0.0]
    assert t[1]["result"] == {"moved": 1.0}
    assert len(t[0]["args"][0]["matrix"]) == 4


def test_every_executed_line_is_reported():
    _, _, lines = run("x = 0\nFOR i = 1 TO 3\nx = x + i\nEND\nIF x == 6 THEN\nCALL look(centre)\nEND")
    assert [l for l, _ in lines] == [1, 2, 3, 2, 3, 2, 3, 2, 5, 6]


def test_control_flow_values():
    it, _, _ = run("n = 0\nWHILE n < 5 DO\nn = n + 2\nEND\nIF n == 6 AND NOT n < 0 THEN\nr = 1\nELSE\nr = 2\nEND\n"
                   "FOR k = 10 TO 1 STEP -3\ns = k\nEND")
    assert it.vars["n"] == 6.0 and it.vars["r"] == 1.0 and it.vars["s"] == 1.0


@pytest.mark.parametrize("src,line,module,fragment", [
    ("CALL look(centre)\nCALL boom(1)\nCALL look(centre)", 2, "find-part", "no part below the hand in 3 tries"),
    ("CALL crash()", 1, "crash", "ZeroDivisionError"),
    ("x = 1/0", 1, "", "division by zero"),
    ("CALL look(nowhere)", 1, "", "undefined name 'nowhere'"),
    ("CALL nothere()", 1, "", "unknown module"),
    ("WHILE 1 DO\nEND", 1, "", "endless loop"),
])
def test_stops_at_the_first_failure_with_line_and_module(src, line, module, fragment):
    reg, calls = make_registry()
    it = Interpreter(ctx(), registry=reg, max_steps=1000)
    with pytest.raises(PlanFailure) as ei:
        it.run(parse(src, "p.txt"))
    f = ei.value
    assert (f.line, f.module) == (line, module)
    assert fragment in f.message
    assert str(f).startswith(f"p.txt:{line}:")
    assert ("look", (0.0, 300.0, 0.0)) not in calls[1:]  # nothing after the failure ran


def test_not_implemented_modules_stop_the_plan_and_say_so():
    reg, _ = make_registry()

    @behaviour("later", objective="lands in another issue", registry=reg)
    def later(ctx):
        raise NotImplementedYet("later")

    it = Interpreter(ctx(), registry=reg)
    with pytest.raises(PlanFailure) as ei:
        it.run(parse("CALL look(centre)\nCALL later()\nCALL look(centre)", "plan.txt"))
    assert ei.value.line == 2 and ei.value.module == "later"
    assert "not implemented yet" in ei.value.message
    assert it.trace[-1].result == {"failed": NotImplementedYet("later").reason}
    assert len(it.trace) == 2


def test_a_registered_plan56_module_is_dispatched_by_the_default_registry():
    it = Interpreter(ctx(), registry=default_registry())
    with pytest.raises(PlanFailure) as ei:  # our fake devices cannot do anything: whatever it is, it stops at line 1
        it.run(parse("CALL zget(centre:RZ(0))\nCALL zput(centre)", "p.txt"))
    assert ei.value.line == 1 and ei.value.module


def test_cell_locations_and_constants_seed_the_variables():
    it = Interpreter(ctx(), registry=make_registry()[0])
    assert it.vars["centre"].position == (0.0, 300.0, 0.0) and it.vars["gap"] == 2.0
    it2 = Interpreter(ctx(), symbols={"b1.get": Transform.identity()}, registry=make_registry()[0])
    assert "b1.get" in it2.vars and "centre" not in it2.vars
