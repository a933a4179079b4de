"""The device seam: a cell says which robot manipulates and which carries which cameras (thesis §4.3, §5.1, §6.2).

Modules get named devices (``somass.devices.Cell``) and ask the context for
them by role or name; a cell that lacks one fails by name
(:class:`~somass.devices.MissingDevice`).  The simulator builds whatever the
cell declares: chapter 4's rig by default, chapter 5's two fixed cameras and
chapter 6's stereo head on the Adept as declarations (``tests/cells/``).
"""
from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from sim.cell import build
from somass.cellfile import CellFileError, DeviceDecl, HeadDecl, load_cell, parse_cell
from somass.cli import cli
from somass.context import Context
from somass.devices import Cell, HandShape, MissingDevice
from somass.data import default_cell

ROOT = Path(__file__).resolve().parents[1]
CELLS = Path(__file__).resolve().parent / "cells"
DEFAULT = (ROOT / "plans" / "cells" / "default.toml").read_text(encoding="utf-8")


def test_the_bundled_cells_keep_chapter_4s_rig():
    for name in ("default", "reach"):
        d = load_cell(ROOT / "plans" / "cells" / f"{name}.toml").devices
        assert d == DeviceDecl() == DeviceDecl("adept", (HeadDecl("rtx", ("eye",)),
                                                         HeadDecl("stereo", ("left", "right"))), (), "eye")
    c = build(default_cell(), 3)
    dv = c.devices
    assert set(dv.heads) == {"rtx", "stereo"} and set(dv.cameras) == {"eye", "left", "right"}
    assert dict(dv.carriers) == {"eye": "rtx", "left": "stereo", "right": "stereo"} and dv.primary == "eye"
    assert dv.heads["rtx"] is c.rig.head and dv.cameras["eye"] is c.rig.camera
    assert dv.hand_shape == HandShape(60.0, 8.0, 20.0, 16.0) and dv.edge.thickness == 10.0
    # the stereo head stands by: the observer does not show it until it is used
    assert [s.owner for s in c.rig.bodies()] == ["rtx"]


def test_a_cell_without_devices_has_the_default_rig():
    text = DEFAULT[:DEFAULT.index("[devices]")] + DEFAULT[DEFAULT.index("[camera]"):]
    assert "[devices" not in text
    assert parse_cell(text, "c.toml").devices == DeviceDecl()


def test_chapter_5_two_fixed_cameras_and_the_rtx_manipulating_builds():
    c = build(CELLS / "chapter5.toml", 1)
    dv = c.devices
    assert c.spec.devices.manipulator == "rtx" and dict(dv.heads) == {}
    assert set(dv.cameras) == {"left", "right"} and dict(dv.carriers) == {} and dv.primary is None
    assert c.spec.adept.repeatability == 0.5 and c.spec.adept.accuracy == 3.0     # the RTX's errors, from [rtx]
    for name, cam in dv.cameras.items():
        assert cam.lens.sees(c.spec.locations["centre"][:3])                      # aimed at the work
        assert cam.grab().shape == (512, 512)
    left, right = (c.rig.stands[n] for n in ("left", "right"))
    assert abs(left[0] - -300.0) <= 20.0 and abs(right[0] - 300.0) <= 20.0      # within the spread of its stand
    assert build(CELLS / "chapter5.toml", 1).rig.stands == c.rig.stands != build(CELLS / "chapter5.toml", 2).rig.stands


def test_chapter_6_the_adept_carrying_the_stereo_head_builds():
    c = build(CELLS / "chapter6.toml", 1)
    dv = c.devices
    assert set(dv.heads) == {"adept"} and dict(dv.carriers) == {"left": "adept", "right": "adept"}
    ctx = Context(dv)
    assert ctx.head_of("left") is ctx.head("adept") is ctx.head_of("right")
    ctx.head("adept").move(10.0, 0.0, 0.0)
    ctx.head("adept").wait()
    assert ctx.camera("left").grab().shape == (512, 512)


def _cell(**kw) -> Cell:
    return Cell(clock=None, hand=object(), gripper=object(), name="x", **kw)


@pytest.mark.parametrize("ask,message", [
    (lambda ctx: ctx.camera("eye"), "the cell 'x' has no camera 'eye' (it has: left, right)"),
    (lambda ctx: ctx.camera(), "the cell 'x' has no primary camera (it has: left, right)"),
    (lambda ctx: ctx.head_of("left"), "the cell 'x' has no head carrying the camera 'left' (that camera is fixed"),
    (lambda ctx: ctx.carried_camera(), "the cell 'x' has no primary camera"),
    (lambda ctx: ctx.head("rtx"), "the cell 'x' has no camera head 'rtx' (it has none)"),
    (lambda ctx: ctx.edge(), "the cell 'x' has no sweeping edge"),
])
def test_a_missing_device_is_named(ask, message):
    ctx = Context(_cell(cameras={"left": object(), "right": object()}))
    with pytest.raises(MissingDevice) as e:
        ask(ctx)
    assert str(e.value).startswith(message)


def test_the_accessors_hand_over_the_named_devices():
    head, eye = object(), object()
    ctx = Context(_cell(heads={"rtx": head}, cameras={"eye": eye}, carriers={"eye": "rtx"}, primary="eye",
                        hand_shape=HandShape(finger_thickness=5.0)))
    assert ctx.camera() is eye and ctx.camera("eye") is eye and ctx.head_of() is head
    assert ctx.carried_camera() == (head, eye) and ctx.hand_shape.finger_thickness == 5.0
    assert not hasattr(ctx.cell, "camera") and not hasattr(ctx.cell, "head")   # devices by name only


def test_a_module_on_a_cell_without_its_camera_fails_by_name(tmp_path):
    plan = tmp_path / "m.txt"
    plan.write_text("CALL sinit()\nCALL meeting()\n", encoding="utf-8")
    r = CliRunner().invoke(cli, ["run", str(plan), "--cell", str(CELLS / "chapter5.toml")])
    assert r.exit_code == 1, r.output
    assert "meeting: " in r.output and "the cell 'chapter5' has no primary camera (it has: left, right)" in r.output
    assert "Traceback" not in r.output


@pytest.mark.parametrize("devices,field,words", [
    ('manipulator = "robby"', "devices.manipulator", "expected one of adept, rtx"),
    ('manipulator = "adept"\n[devices.heads]\nadept = ["eye"]', "devices.heads.adept", "is the manipulator"),
    ('[devices.heads]\nrtx = ["eye"]\nstereo = ["eye", "right"]', "devices", "two cameras are called 'eye'"),
    ('fixed = ["left"]', "devices.fixed", "has no [fixed.left] table"),
    ('camera = "eye"\nfixed = ["top"]', "devices.camera", "not one of the cell's cameras"),
    ('hands = 2', "devices.hands", "unknown key"),
])
def test_bad_device_declarations_are_named(devices, field, words, tmp_path):
    head = DEFAULT[:DEFAULT.index("[devices]")]
    tail = DEFAULT[DEFAULT.index("[camera]"):]
    text = head + "[devices]\n" + devices + "\n\n" + tail
    f = tmp_path / "x.toml"
    f.write_text(text, encoding="utf-8")
    from sim.cellfile import load

    with pytest.raises(CellFileError) as e:
        load(f)
    assert e.value.field == field and words in str(e.value)
