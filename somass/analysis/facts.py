"""The world facts a module's specification may assume, establish or break (thesis §7.2, §7.3, §3.5).

Chapter 7 analyses each module by what it assumes about the world and what
it leaves the world in for the next: ``zget`` "assumes that the part will be
in a predefined location" and "relies on ``zpatget`` ... to put the part in a
predefined location" (§7.2); ``head-follow``'s "postcondition is that the
hand is near the part ... with the camera aiming at the part" (§7.3).  The
thesis's third principle (§3.3, §3.5: "communicating via the world") makes
these facts the real interface between modules: a module hands the next one
a world in a state, not a pile of coordinates.

This file is the whole vocabulary.  A specification names facts in
``requires`` (preconditions), ``ensures`` (postconditions) and ``breaks``
(what it leaves false: ``zput`` releases the part), written ``name`` or
``name(arg)``.  *arg* is one of the module's own parameters (``loc``, ``p``)
or, for a module that works on the part below the hand without being told
where it is, the word ``part``.  At a plan's ``CALL`` the parameter is bound
to the location variable the plan passes (``b4.get`` in
``zget(b4.get:RZ(0))``), so ``somass check`` can walk a plan with the facts
the calls before have established (:mod:`somass.lang.world_check`).

A fact marked *given* holds at the start of a plan for every argument,
because the cell is set up so (the parts are presented near their nominal
places, §4.7; the hand starts empty); it holds until a module breaks it.  Every other fact holds
only once a module has established it.

Nothing here is checked against the simulated world: the facts are what
the modules' designers rely on, stated so that a plan can be checked before
anything moves.
"""
from __future__ import annotations

import re
from dataclasses import dataclass


@dataclass(frozen=True)
class FactKind:
    """One entry of the vocabulary: a fact's name, whether it takes a location, and what it means."""

    name: str
    arity: int          #: 0 (a fact about the cell) or 1 (about the part at a location)
    meaning: str
    section: str
    given: bool = False  #: true at a plan's start for every argument (the cell is set up so)


#: The vocabulary (§7.2, §7.3, §7.4, §7.5).  Adding a fact here is the only way a spec may name it.
FACTS: tuple[FactKind, ...] = (
    FactKind("part-near-nominal", 1,
             "the part lies near its nominal location p: within the range the acquiring modules cope with "
             "(about ±30 mm and ±40°)", "§4.7, §4.8", given=True),
    FactKind("part-at-nominal", 1,
             "the part is at p within the capture range of the fingers' snap, so that a grasp at p centres it",
             "§4.1.3, §7.2"),
    FactKind("gaps-around", 1,
             "the place p is padded by gaps large enough for the parts' dimensional tolerance (the planner's "
             "offsets, written by zpcalc)", "§4.1.2, fig. 4-3, §7.2"),
    FactKind("part-placed", 1, "the part rests at its place p in the assembly, released", "§4.1.3, §7.2"),
    FactKind("hand-empty", 0, "the fingers hold nothing (they may be opened and closed freely); a cell starts so",
             "§4.1.3, §4.6", given=True),
    FactKind("part-in-hand", 0, "the fingers hold a part, in the grasp the planner chose", "§7.2"),
    FactKind("camera-sees-hand", 0, "the hand and its marker are in the camera's view", "§4.5, §7.3"),
    FactKind("hand-above", 1,
             "the hand is still above the part at p, 2h above its top (head-follow-hand-to's postcondition)",
             "§4.4.1, §7.3"),
    FactKind("camera-aimed-at", 1,
             "the camera aims at the part at p, the hand high in the view (head-look-down)", "§7.3, fig. 7-2"),
    FactKind("hand-near", 1,
             "the hand is close to the part's top edge, parallel to it (hand-approach's postcondition)",
             "§4.4.1, §7.3"),
    FactKind("T-valid", 0,
             "the single camera's image map T is a fair estimate: built from the hand's own moves, and the "
             "camera has not moved since", "§4.4.2"),
    FactKind("J-valid", 0,
             "the stereo map J from calibrate is valid: the cameras have not moved since it was estimated",
             "§5.2, §5.7, §7.4"),
)

#: What a module may name instead of one of its parameters: the part it works on, left implicit.
IMPLICIT_PART = "part"

_BY_NAME = {f.name: f for f in FACTS}
_FORM = re.compile(r"^([A-Za-z][A-Za-z0-9-]*)(?:\(([A-Za-z_][A-Za-z0-9_]*)\))?$")


class FactError(ValueError):
    """A fact a specification names that the vocabulary does not have, or with the wrong argument."""


@dataclass(frozen=True)
class Fact:
    """A fact as a specification writes it: ``part-at-nominal(loc)``, ``hand-empty``."""

    name: str
    arg: str | None = None

    @property
    def kind(self) -> FactKind:
        return _BY_NAME[self.name]

    def __str__(self) -> str:
        return self.name if self.arg is None else f"{self.name}({self.arg})"

    def bound(self, subject: str | None) -> str:
        """The fact about a plan's variable: ``part-at-nominal(b4.get)``."""
        return self.name if self.arg is None else f"{self.name}({subject})"


def fact_kind(name: str) -> FactKind | None:
    return _BY_NAME.get(name)


def parse_fact(text: str, params: tuple[str, ...] = ()) -> Fact:
    """Read ``name`` or ``name(arg)``, checked against the vocabulary and the module's parameter names.

    Raises :class:`FactError` naming the fact, with a did-you-mean.
    """
    import difflib

    m = _FORM.match(text.strip()) if isinstance(text, str) else None
    if m is None:
        raise FactError(f"fact {text!r} is not written name or name(parameter)")
    name, arg = m.group(1), m.group(2)
    kind = _BY_NAME.get(name)
    if kind is None:
        close = difflib.get_close_matches(name, list(_BY_NAME), n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise FactError(f"unknown fact '{name}' (not in somass.analysis.facts){hint}")
    if kind.arity == 0 and arg is not None:
        raise FactError(f"fact '{name}' takes no argument, but is written {text!r}")
    if kind.arity == 1:
        if arg is None:
            raise FactError(f"fact '{name}' is about a location: write {name}(parameter)")
        if arg != IMPLICIT_PART and arg not in params:
            raise FactError(f"fact {text!r}: '{arg}' is not a parameter of the module "
                            f"(nor '{IMPLICIT_PART}', the part it works on)")
    return Fact(name, arg)
