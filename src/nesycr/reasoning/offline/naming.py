"""Action names read off what an operator does, so a renamed scene gets renamed actions.

The name is a verb for the kind of change followed by the objects involved in CamelCase,
e.g. ``GraspRedCube``, ``ReleaseRedCubeIntoToyBox``, ``OpenHingeLidWithHingeHandle``. It
is computed from the preconditions and effects alone (never from the objects' names'
meaning), so the same change always gets the same name.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

from nesycr.reasoning.offline.families import GRIPPER, HOLD, NEAR, PHYSICAL, SUCTION, families_in
from nesycr.symbolic.atoms import Condition, Forall, Literal

_SPLIT = re.compile(r"[^A-Za-z0-9]+")

_VERBS = {
    GRIPPER: {
        "approach": "Approach",
        "grasp": "Grasp",
        "release": "Release",
        "drag": "Sweep",
        "engage": "Close",
        "free": "Open",
        "tool": "Gripper",
    },
    SUCTION: {
        "approach": "AlignWith",
        "grasp": "AttachTo",
        "release": "Detach",
        "drag": "Drag",
        "engage": "Activate",
        "free": "Deactivate",
        "tool": "Vacuum",
    },
}


def camel(name: str) -> str:
    """`red_cube` -> `RedCube`; keeps digits, drops separators."""
    return "".join(part[:1].upper() + part[1:] for part in _SPLIT.split(name) if part)


def _positive_atoms(conditions: Iterable[Condition]) -> list[Literal]:
    return [c for c in conditions if isinstance(c, Literal) and c.positive]


def action_kind(preconditions: Iterable[Condition], effects: Iterable[Literal]) -> tuple[str, str]:
    """(verb, rest of the name) for the change an operator makes; the name is their concatenation."""
    pre = [c for c in preconditions if not isinstance(c, Forall)]
    effects = tuple(effects)
    used = {lit.atom.predicate for lit in (*pre, *effects)}
    found = families_in(used)
    family = next(iter(found)) if len(found) == 1 else GRIPPER
    verbs = _VERBS[family]
    added = [e.atom for e in effects if e.positive]
    removed = [e.atom for e in effects if not e.positive]
    held = {lit.atom.args[0] for lit in _positive_atoms(pre) if lit.atom.predicate in HOLD}
    near = {lit.atom.args[0] for lit in _positive_atoms(pre) if lit.atom.predicate in NEAR}

    def placed(obj: str) -> str:
        for atom in added:
            if atom.args and atom.args[0] == obj and atom.predicate in PHYSICAL and len(atom.args) == 2:
                word = {"InsideOf": "Into", "OnTopOf": "Onto", "OverOf": "Over"}[atom.predicate]
                return word + camel(atom.args[1])
        return ""

    for atom in removed:
        if atom.predicate in HOLD:
            return verbs["release"], camel(atom.args[0]) + placed(atom.args[0])
    for atom in added:
        if atom.predicate in HOLD:
            return verbs["grasp"], camel(atom.args[0])
    for atom in (*added, *removed):
        if atom.predicate in {"Open", "Closed"}:
            opening = (atom.predicate == "Open") == (atom in added)
            tool = sorted(held)
            return ("Open" if opening else "Close"), camel(atom.args[0]) + (
                "With" + camel(tool[0]) if tool else ""
            )
    for atom in added:
        if atom.predicate in NEAR:
            return verbs["approach"], camel(atom.args[0])
    for atom in (*added, *removed):
        if atom.predicate in PHYSICAL and atom.args:
            obj = atom.args[0]
            verb = "Move" if obj in held else verbs["drag"] if obj in near else "Shift"
            return verb, camel(obj) + placed(obj)
    for atom in added:
        if atom.predicate in (family.engaged, family.free):
            return verbs["engage" if atom.predicate == family.engaged else "free"], verbs["tool"]
    objects = dict.fromkeys(a for lit in effects for a in lit.atom.args)
    return "Change", "".join(camel(o) for o in objects)


def action_name(preconditions: Iterable[Condition], effects: Iterable[Literal]) -> str:
    verb, rest = action_kind(preconditions, effects)
    return verb + rest
