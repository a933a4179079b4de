"""Faults injected into a built cell, never told to the modules (thesis §4.1.4, §4.7; docs/architecture.md §6).

The thesis measures reliability by counting runs in a cell that misbehaves
the way real cells do: the RTX is inaccurate and has backlash (§5.6), the
lamp is not the one the thresholds were tuned under (§4.6, §8.2.3), parts lie
elsewhere than the plan says (§4.7's ±30 mm), grasps slip (§4.1.3).  A fault
here is one such misbehaviour, made worse on purpose, so that ``somass
trials --fault SPEC`` can count how a behavioural module copes.

A fault acts only on the truth side of the cell: the renderer's lamp, the
RTX's error model, a part's body, the camera head's true pose, the world's
grasp.  Nothing a module holds changes type or gains a method, so a module
meets a fault exactly as it would meet a bad day in the lab: through what its
sensors report.  Every draw comes from its own named stream
(``sim.seeds.stream(seed, "fault/<kind>")``), so a fault never shifts the
numbers of the unfaulted cell, and the same seed gives the same faulted run.

Specs (``--fault``, repeatable):

* ``camera-bump:DEG,MM[@T]`` — at sim time T seconds (default
  :data:`DEFAULT_BUMP_TIME_S`) the RTX's camera is knocked: turned by DEG
  degrees and shifted by MM mm, in directions drawn from the seed; the knock
  stays (every later landing is off by as much).  On a cell with fixed
  cameras and no camera head (chapter 5's pair) one of the fixed cameras,
  drawn from the seed, is knocked on its stand the same way; without @T the
  time is drawn from the seed, uniformly in :data:`FIXED_BUMP_WINDOW_S`
  (within a three-block stack, so mostly in the middle of a pick);
* ``lighting:F`` — the lamp's ambient and diffuse shares times F;
* ``backlash:F`` — the RTX's pan and tilt backlash times F;
* ``part-shift:ID,MM`` — part ID moved MM mm (direction drawn from the seed)
  after the plan was written, before the run;
* ``grip-slip:P`` — each grasp slips out of the fingers with probability P as
  the part is lifted.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from typing import Any, Iterable

from sim import seeds

#: Default time of a camera bump (s of sim time): about half way through a
#: vision-guided chair (plan56-reach on the reach cell ran 662 s at seed 1000;
#: the sensorless chair runs ~190 s, so there the knock comes after it ends and
#: costs nothing, as it should: no module of that plan looks).
DEFAULT_BUMP_TIME_S = 300.0
#: Sim seconds within which a fixed camera's bump comes when the spec gives no time: a stereo stack
#: (plans/stack-blocks.txt on the stereo cell) runs some 40-45 s of sim time, its first pick from about 3 s.
FIXED_BUMP_WINDOW_S = (5.0, 35.0)
#: How far (mm) the hand rises above where it closed on a part before a
#: slipping grasp lets go: the part slips as it is lifted (§4.1.3's lift).
SLIP_RISE_MM = 10.0
#: The largest factors a user may ask for: beyond these the fault is no longer
#: a misbehaving cell but a different one (a lamp 10× brighter saturates every frame).
MAX_FACTOR = 10.0
#: The largest knock or shift (mm, degrees) accepted: more is a different cell layout.
MAX_SHIFT_MM = 500.0
MAX_BUMP_DEG = 90.0

KINDS = ("camera-bump", "lighting", "backlash", "part-shift", "grip-slip")

_NUMBER = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"


class FaultError(ValueError):
    """A fault spec that cannot be parsed or applied; the message names the spec and what is wrong."""


@dataclass(frozen=True)
class Fault:
    """One parsed fault: its kind, its numbers, and (for part-shift) the part; ``text`` is its canonical spec."""

    kind: str
    values: tuple[float, ...]
    part: str | None = None
    at: float | None = None

    @property
    def text(self) -> str:
        nums = ",".join(f"{v:g}" for v in self.values)
        if self.kind == "part-shift":
            return f"part-shift:{self.part},{nums}"
        if self.kind == "camera-bump" and self.at is not None:
            return f"camera-bump:{nums}@{self.at:g}"
        return f"{self.kind}:{nums}"


def _num(spec: str, s: str, what: str) -> float:
    if not re.fullmatch(_NUMBER, s.strip()):
        raise FaultError(f"--fault {spec!r}: error: {what} must be a number, not {s.strip()!r}")
    v = float(s)
    if not math.isfinite(v):
        raise FaultError(f"--fault {spec!r}: error: {what} must be finite")
    return v


def _range(spec: str, v: float, lo: float, hi: float, what: str) -> float:
    if not lo <= v <= hi:
        raise FaultError(f"--fault {spec!r}: error: {what} must be in [{lo:g}, {hi:g}], not {v:g}")
    return v


def parse(spec: str) -> Fault:
    """Parse one ``--fault`` spec; raises :class:`FaultError` naming the spec and the field."""
    kind, sep, rest = spec.strip().partition(":")
    kind = kind.strip().lower()
    if not sep or kind not in KINDS:
        from difflib import get_close_matches

        near = get_close_matches(kind, KINDS, n=1)
        hint = f" (did you mean {near[0]}?)" if near else ""
        raise FaultError(f"--fault {spec!r}: error: unknown fault kind {kind!r}{hint}; "
                         f"write one of {', '.join(k + ':...' for k in KINDS)}")
    if kind == "camera-bump":
        body, at_sep, at = rest.partition("@")
        fields = body.split(",")
        if len(fields) != 2:
            raise FaultError(f"--fault {spec!r}: error: write camera-bump:DEG,MM[@T] (degrees, mm, sim seconds)")
        deg = _range(spec, _num(spec, fields[0], "DEG"), 0.0, MAX_BUMP_DEG, "DEG")
        mm = _range(spec, _num(spec, fields[1], "MM"), 0.0, MAX_SHIFT_MM, "MM")
        t = _range(spec, _num(spec, at, "T"), 0.0, math.inf, "T") if at_sep else None
        return Fault(kind, (deg, mm), at=t)
    if kind in ("lighting", "backlash"):
        f = _range(spec, _num(spec, rest, "F"), 0.0, MAX_FACTOR, "F")
        return Fault(kind, (f,))
    if kind == "grip-slip":
        return Fault(kind, (_range(spec, _num(spec, rest, "P"), 0.0, 1.0, "P"),))
    fields = rest.split(",")
    if len(fields) != 2 or not re.fullmatch(r"[A-Za-z_][\w.]*", fields[0].strip()):
        raise FaultError(f"--fault {spec!r}: error: write part-shift:ID,MM (a part id such as b4, then mm)")
    mm = _range(spec, _num(spec, fields[1], "MM"), 0.0, MAX_SHIFT_MM, "MM")
    return Fault(kind, (mm,), part=fields[0].strip())


def parse_all(specs: Iterable[str]) -> tuple[Fault, ...]:
    """Parse every spec, in order (the order they are applied in)."""
    return tuple(parse(s) for s in specs)


# --- the hooks ------------------------------------------------------------------


def _relight(renderer: Any, factor: float) -> None:
    """Scale a renderer's lamp, and the shadow albedo it derived from the lamp when it was built."""
    import numpy as np

    from sim.render import CLOTH, grey

    lamp = renderer.lamp
    renderer.lamp = replace(lamp, ambient=lamp.ambient * factor, diffuse=lamp.diffuse * factor)
    shadow = np.array(CLOTH, dtype=float) * renderer.lamp.ambient
    renderer._shadow_albedo = {1: np.array([grey(shadow)]), 3: shadow}
    renderer._radiance.clear()
    renderer._bg.clear()
    renderer._bg_key = None


def _grabbers(rig: Any) -> list[Any]:
    """Every camera of the rig, the observer's too (by name where the rig keeps them by name)."""
    named = getattr(rig, "cameras", None)
    if isinstance(named, dict):
        grabbers = list(named.values())
    else:
        grabbers = [getattr(rig, n, None) for n in ("camera", "left", "right")]
    grabbers.append(getattr(rig, "overview", None))
    seen: list[Any] = []
    for g in grabbers:
        if g is not None and all(g is not s for s in seen):
            seen.append(g)
    return seen


def _scale_lamp(simcell: Any, factor: float) -> None:
    """Every camera of the rig sees the same lamp: wrap each grabber's renderer factory."""
    rig = simcell.rig
    if rig is None:
        raise FaultError("--fault lighting: error: this cell has no cameras to light")
    for grabber in _grabbers(rig):
        if grabber._renderer is not None:
            _relight(grabber._renderer, factor)
            continue
        make = grabber._make

        def lit(make=make):
            r = make()
            _relight(r, factor)
            return r
        grabber._make = lit


def _rtx(simcell: Any, kind: str):
    head = getattr(simcell.rig, "head", None) if simcell.rig is not None else None
    if head is None or not hasattr(head, "errors"):
        raise FaultError(f"--fault {kind}: error: this cell has no RTX camera head")
    return head


def _scale_backlash(simcell: Any, factor: float) -> None:
    head = _rtx(simcell, "backlash")
    e = head.errors
    head.errors = replace(e, backlash_pan=e.backlash_pan * factor, backlash_tilt=e.backlash_tilt * factor)


def _shift_part(simcell: Any, fault: Fault, seed: int) -> None:
    world = simcell.world
    name = fault.part
    if name not in world.parts:
        raise FaultError(f"--fault {fault.text!r}: error: the cell has no part {name!r} "
                         f"(it has {', '.join(sorted(world.parts))})")
    rng = seeds.stream(seed, f"fault/part-shift/{name}")
    a = float(rng.uniform(0.0, 2.0 * math.pi))
    p = world.parts[name]
    p.x += fault.values[0] * math.cos(a)
    p.y += fault.values[0] * math.sin(a)
    world._drop(p, cause="fault: part-shift")


@dataclass
class CameraBump:
    """World actor: at sim time ``at`` the camera head's true pose is knocked, and stays knocked."""

    world: Any
    head: Any
    at: float
    turn_heading: float
    turn_pitch: float
    offset: tuple[float, float, float]
    done: bool = False

    def knock(self, aim):
        from sim.head import Aim

        p = tuple(a + b for a, b in zip(aim.position, self.offset))
        return Aim(p, aim.heading + self.turn_heading, aim.pitch + self.turn_pitch)

    def step(self, dt: float) -> None:
        if self.done or self.world.now < self.at:
            return
        self.done = True
        h = self.head
        h._truth, h._from, h._to = self.knock(h._truth), self.knock(h._from), self.knock(h._to)
        land = h.land
        h.land = lambda before, after: self.knock(land(before, after))


@dataclass
class FixedCameraBump:
    """World actor: at sim time ``at`` a fixed camera is turned about a seeded axis and shifted, and stays so."""

    world: Any
    mount: Any
    name: str
    at: float
    axis: tuple[float, float, float]
    degrees: float
    offset: tuple[float, float, float]
    done: bool = False

    def step(self, dt: float) -> None:
        if self.done or self.world.now < self.at:
            return
        self.done = True
        import cv2
        import numpy as np

        from sim.camera import PinholeCamera
        from somass.geometry import Transform

        lens = self.mount.lens
        r, _ = cv2.Rodrigues(np.radians(self.degrees) * np.asarray(self.axis, dtype=float))
        m = np.array(lens.pose.matrix, dtype=float)
        m[:3, :3] = r @ m[:3, :3]                 # turned about its own optical centre
        m[:3, 3] = m[:3, 3] + np.asarray(self.offset)
        self.mount.lens = PinholeCamera(Transform(m), lens.focal, lens.size)


def _bump_fixed(simcell: Any, fault: Fault, seed: int) -> None:
    mounts = getattr(simcell.rig, "mounts", {}) if simcell.rig is not None else {}
    if not mounts:
        raise FaultError(f"--fault {fault.text!r}: error: this cell has no camera head and no fixed camera")
    rng = seeds.stream(seed, "fault/camera-bump")
    deg, mm = fault.values
    names = sorted(mounts)
    name = names[int(rng.integers(len(names)))]
    u = rng.normal(0.0, 1.0, 3)
    u = u / max(float(sum(v * v for v in u)) ** 0.5, 1e-9)
    d = rng.normal(0.0, 1.0, 3)
    d = d / max(float(sum(v * v for v in d)) ** 0.5, 1e-9)
    at = float(rng.uniform(*FIXED_BUMP_WINDOW_S)) if fault.at is None else fault.at
    axis = (float(u[0]), float(u[1]), float(u[2]))
    shift = (float(mm * d[0]), float(mm * d[1]), float(mm * d[2]))
    simcell.world.add_actor(FixedCameraBump(simcell.world, mounts[name], name, at, axis, deg, shift))


def _bump_camera(simcell: Any, fault: Fault, seed: int) -> None:
    head = getattr(simcell.rig, "head", None) if simcell.rig is not None else None
    if head is None and getattr(simcell.rig, "mounts", None):
        _bump_fixed(simcell, fault, seed)
        return
    if head is None:
        raise FaultError(f"--fault {fault.text!r}: error: this cell has no camera head")
    rng = seeds.stream(seed, "fault/camera-bump")
    deg, mm = fault.values
    phi = float(rng.uniform(0.0, 2.0 * math.pi))
    u = rng.normal(0.0, 1.0, 3)
    u = u / max(float(sum(v * v for v in u)) ** 0.5, 1e-9)
    at = DEFAULT_BUMP_TIME_S if fault.at is None else fault.at
    simcell.world.add_actor(CameraBump(simcell.world, head, at, deg * math.cos(phi), deg * math.sin(phi),
                                       tuple(float(mm * v) for v in u)))


@dataclass
class GripSlip:
    """World actor: each new grasp slips with probability ``p`` once the hand has lifted the part a little."""

    world: Any
    p: float
    rng: Any
    seen: int = 0
    armed: tuple[str, float] | None = None   #: (part, hand z at the grasp) of a grasp that will slip
    slips: int = 0

    def step(self, dt: float) -> None:
        w = self.world
        events = w.events
        while self.seen < len(events):
            e = events[self.seen]
            self.seen += 1
            if e.kind == "grasp" and float(self.rng.uniform()) < self.p:
                self.armed = (e.part, float(w.hand_pose.position[2]))
        if self.armed is None:
            return
        part, z0 = self.armed
        if w.held != part:
            self.armed = None          # let go (or never held) before the lift: nothing to slip
            return
        if float(w.hand_pose.position[2]) >= z0 + SLIP_RISE_MM:
            self.armed = None
            self.slips += 1
            w.release()


def apply(simcell: Any, faults: Iterable[Fault], seed: int) -> list[Any]:
    """Inject *faults* into the built *simcell* before the run; returns the actors added (for tests)."""
    actors: list[Any] = []
    for f in faults:
        if f.kind == "lighting":
            _scale_lamp(simcell, f.values[0])
        elif f.kind == "backlash":
            _scale_backlash(simcell, f.values[0])
        elif f.kind == "part-shift":
            _shift_part(simcell, f, seed)
        elif f.kind == "camera-bump":
            _bump_camera(simcell, f, seed)
            actors.append(simcell.world.actors[-1])
        elif f.kind == "grip-slip":
            slip = GripSlip(simcell.world, f.values[0], seeds.stream(seed, "fault/grip-slip"))
            simcell.world.add_actor(slip)
            actors.append(slip)
        else:  # parse() admits only KINDS
            raise AssertionError(f"unknown fault kind {f.kind}")
    return actors
