"""Every fault kind ends in a verified run or a failure naming the module and the assumption (thesis §4.7).

Never a traceback (a Python exception escaping a module), never a false
"verified" (a verified assembly has every part in place).  Each fault must
also change the run it is injected into, or the test would pass with faults
that do nothing.  The vision faults run a short plan (``sinit``, one
``reach``) on the reach cell; the others the sensorless chair.
"""
from __future__ import annotations

import functools

import pytest

from somass.cli import trial_run
from somass.trials.outcome import outcome
from somass.trials.spec import TrialSpec

REACH_PLAN = "CALL sinit()\nCALL reach(b4.get)\n"
#: The seed of these tests (a report seed: not one the modules were tuned on).
SEED = 1000


@pytest.fixture(scope="module")
def reach_plan(tmp_path_factory):
    p = tmp_path_factory.mktemp("plans") / "reach-b4.txt"
    p.write_text(REACH_PLAN, encoding="utf-8")
    return str(p)


@functools.lru_cache(maxsize=None)
def _trial(plan: str, cell: str | None, faults: tuple[str, ...]) -> dict:
    """One trial (cached: the unfaulted runs are shared by the tests)."""
    return trial_run(TrialSpec.make(plan, cell=cell, faults=faults).as_dict(), SEED)


def _check(result: dict) -> None:
    o = outcome(result)
    assert not o.crashed, f"a Python error escaped a module: {o.message}"
    if o.verified:
        assert result["error"] is None
        assert all(p["in_place"] for p in result["parts"].values())
    else:
        assert o.module, result
        assert o.message and len(o.message) > 10, result


def _differs(a: dict, b: dict) -> bool:
    keys = ("sim_time_s", "error", "parts", "verified", "events")
    return any(a.get(k) != b.get(k) for k in keys)


@pytest.mark.parametrize("fault", ["camera-bump:4,15@0", "lighting:0.5", "lighting:1.6", "backlash:8"])
def test_vision_faults(reach_plan, fault):
    clean = _trial(reach_plan, "reach", ())
    hit = _trial(reach_plan, "reach", (fault,))
    _check(hit)
    assert _differs(clean, hit), f"{fault} changed nothing"


@pytest.mark.parametrize("fault, module, says", [
    ("grip-slip:1", "zget", "slipped"),
    # zpatget's sweeps square a part shifted 45 mm (verified, the same to the rounding); 150 mm is out of their reach
    ("part-shift:b4,150", "zget", "not under the fingers"),
])
def test_cell_faults(fault, module, says):
    clean = _trial("chair", None, ())
    hit = _trial("chair", None, (fault,))
    _check(hit)
    assert _differs(clean, hit), f"{fault} changed nothing"
    assert outcome(hit).module == module
    assert says in outcome(hit).message


def test_faults_draw_from_their_own_streams():
    """A fault that never fires (P = 0) leaves the run exactly as it was: no other stream moved."""
    clean = _trial("chair", None, ())
    zero = _trial("chair", None, ("grip-slip:0",))
    assert {k: v for k, v in clean.items() if k != "wall_time_s"} == {k: v for k, v in zero.items() if k != "wall_time_s"}


@pytest.mark.parametrize("spec, text", [
    ("camera-bump:3,10", "camera-bump:3,10"), ("camera-bump: 3 , 10 @ 20", "camera-bump:3,10@20"),
    ("LIGHTING:0.70", "lighting:0.7"), ("part-shift:b4,30", "part-shift:b4,30"), ("grip-slip:.25", "grip-slip:0.25"),
])
def test_fault_specs_parse_to_their_canonical_text(spec, text):
    from sim.faults import parse

    assert parse(spec).text == text


@pytest.mark.parametrize("spec, message", [
    ("camera-bump:3", "write camera-bump:DEG,MM[@T]"), ("lighting:x", "F must be a number"),
    ("backlash:-1", "F must be in [0, 10]"), ("part-shift:4,30", "write part-shift:ID,MM"),
    ("grip-slip:nan", "P must be a number"), ("slip:0.3", "unknown fault kind"),
])
def test_bad_fault_specs_name_the_field(spec, message):
    from sim.faults import FaultError, parse

    with pytest.raises(FaultError, match=None) as e:
        parse(spec)
    assert message in str(e.value) and spec in str(e.value)


# --- chapter 5's fixed cameras: a knocked stand (sim.faults.FixedCameraBump) ----------------------------------


def _stereo_bump(seed: int, spec: str = "camera-bump:2,10"):
    from sim.cell import build
    from sim.faults import apply, parse
    from somass.data import lookup

    sc = build(str(lookup("cell", "stereo")), seed)
    before = {n: m.lens for n, m in sc.rig.mounts.items()}
    (actor,) = apply(sc, [parse(spec)], seed)
    return sc, before, actor


def test_a_fixed_camera_is_knocked_at_a_seeded_time_and_stays_knocked():
    import numpy as np

    from sim.faults import FIXED_BUMP_WINDOW_S

    sc, before, bump = _stereo_bump(1000)
    lo, hi = FIXED_BUMP_WINDOW_S
    assert lo <= bump.at <= hi and bump.name in ("left", "right")
    sc.world.advance(bump.at - 0.5)
    assert all(sc.rig.mounts[n].lens is before[n] for n in before)          # not yet
    sc.world.advance(1.0)
    hit, other = sc.rig.mounts[bump.name].lens, "right" if bump.name == "left" else "left"
    assert sc.rig.mounts[other].lens is before[other]                         # one camera only
    a, b = before[bump.name].pose.matrix, hit.pose.matrix
    turn = np.degrees(np.arccos(np.clip((np.trace(a[:3, :3].T @ b[:3, :3]) - 1.0) / 2.0, -1.0, 1.0)))
    assert abs(turn - 2.0) < 1e-6 and abs(np.linalg.norm(b[:3, 3] - a[:3, 3]) - 10.0) < 1e-6
    sc.world.advance(5.0)
    assert sc.rig.mounts[bump.name].lens is hit                               # it stays
    assert sc.devices.cameras[bump.name].grab() is not None


def test_the_same_seed_knocks_the_same_camera_the_same_way_and_at_given_times():
    _, _, a = _stereo_bump(1003)
    _, _, b = _stereo_bump(1003)
    assert (a.name, a.at, a.axis, a.offset) == (b.name, b.at, b.axis, b.offset)
    _, _, c = _stereo_bump(1003, "camera-bump:1,0@12.5")
    assert c.at == 12.5 and c.degrees == 1.0
