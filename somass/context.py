"""What the interpreter hands every behavioural module it calls.

A module sees the cell's devices and nominal constants (``cube``, ``gap``),
and can write to the run's log.  Nothing else: no world state (thesis §3.3).

Devices are asked for by role or by name, through the accessors below, so a
module written for one rig states what it needs and fails by name on a cell
that lacks it (:class:`~somass.devices.MissingDevice`), rather than with an
``AttributeError`` on ``None``: chapter 4's cell carries one camera on the
RTX, chapter 5's has two fixed cameras, chapter 6's a stereo head on the
Adept (thesis §4.3, §5.1, §6.2).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from somass.devices import Arm, Camera, CameraHead, Cell, Edge, Gripper, HandShape, MissingDevice


@dataclass
class Context:
    cell: Cell
    log: Callable[[str], None] = field(default=lambda msg: None)
    #: The dispatcher of module calls: the interpreter installs its own, which records every call; a module
    #: called directly (by a test or an experiment) gets an unrecorded one on its first ``call``.
    calls: Any = field(default=None, repr=False, compare=False)

    def call(self, name: str, *args: Any) -> Any:
        """Call the module *name* (plan or Python spelling) with *args*, as the module now running.

        How one behavioural module uses another (thesis §3.5: modules are
        built from modules): the call is checked against the caller's declared
        ``uses`` (:class:`~somass.registry.UndeclaredCall` names both if it is
        not there), and recorded in the caller's trace record with its own
        simulated and wall time.  Returns what the module returns; its
        :class:`~somass.registry.ModuleFailure` propagates to the caller.
        """
        if self.calls is None:
            from somass.interpreter import Dispatcher
            from somass.registry import default_registry
            self.calls = Dispatcher(default_registry(), lambda: None, keep=False)
        return self.calls.call(self, name, args)

    @property
    def cube(self) -> float:
        """The nominal cube size in mm (the planner's unit)."""
        return float(self.cell.constants.get("cube", 30.0))

    @property
    def gap(self) -> float:
        return float(self.cell.constants.get("gap", 2.0))

    # --- devices by role ----------------------------------------------------
    def hand(self) -> Arm:
        """The manipulator arm (whichever robot manipulates in this cell)."""
        if self.cell.hand is None:
            raise MissingDevice(self.cell.name, "manipulator arm", None)
        return self.cell.hand

    def gripper(self) -> Gripper:
        """The manipulator's gripper."""
        if self.cell.gripper is None:
            raise MissingDevice(self.cell.name, "gripper", None)
        return self.cell.gripper

    def edge(self) -> Edge:
        """The sweeping edge hanging from the hand (``zpatget``, figure 4-6)."""
        if self.cell.edge is None:
            raise MissingDevice(self.cell.name, "sweeping edge", None)
        return self.cell.edge

    @property
    def hand_shape(self) -> HandShape:
        """The hand's nominal size (finger thickness, tip length …) from the cell file's ``[hand]``."""
        return self.cell.hand_shape

    # --- cameras and the heads that carry them -----------------------------
    def camera(self, name: str | None = None) -> Camera:
        """The camera *name*, or, when None, the cell's primary camera (the one a single-camera module uses).

        Raises :class:`MissingDevice`, e.g. ``the cell 'x' has no camera 'eye' (it has: left, right)``.
        """
        return self.cell.camera_named(name)

    def head(self, name: str) -> CameraHead:
        """The camera head (a robot carrying cameras) called *name* (``"rtx"``, ``"stereo"``)."""
        return self.cell.head_named(name)

    def head_of(self, camera: str | None = None) -> CameraHead:
        """The head that carries camera *camera* (the primary camera when None).

        Raises :class:`MissingDevice` when the camera is fixed or the cell has no such camera.
        """
        return self.cell.carrier_of(camera)

    def carried_camera(self, camera: str | None = None) -> tuple[CameraHead, Camera]:
        """``(head, camera)``: a camera and the head that carries it (the primary camera when None).

        What a single-camera module of chapter 4 needs (§4.4: it turns the
        camera it looks through); it fails by name on a cell whose camera is fixed.
        """
        return self.head_of(camera), self.camera(camera)
