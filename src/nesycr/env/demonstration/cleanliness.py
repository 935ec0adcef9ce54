"""Is a demonstration clean? The side effects a person would object to, read off its keyframes.

A clean demonstration moves only what its current action handles and never undoes what it
achieved, because every change between two keyframes becomes part of an operator: a brushed
apple or a lid knocked ajar turns into an effect the world model must explain.

What an action handles: what the tool holds, surrounds or names before or after it; what
rests on or inside a handled object (a fruit on a lid that is opened, cylinders in a drawer
that is closed); the lid or drawer of a handle held; and, for a push with the tool closed on
nothing, the object it moved farthest. A goal achieved is an `InsideOf` that an action added.
"""

from __future__ import annotations

import math
import re

from nesycr.env.demonstration.types import Demonstration, Keyframe
from nesycr.symbolic.atoms import Atom

MOVE_TOLERANCE = 0.01
"""Metres an object may drift between two keyframes (settling) before it counts as moved."""
JOINT_TOLERANCE = 0.02
"""How far (rad or m) a lid or drawer may drift between two keyframes before it counts as moved."""
EFFECTOR = frozenset({"GripperHolding", "VacuumAttached", "GripperSurrounding", "VacuumAligned"})
HOLDING = frozenset({"GripperHolding", "VacuumAttached"})
CLOSED_ON_NOTHING = frozenset({"GripperClosed", "VacuumActive"})
SUPPORT = frozenset({"OnTopOf", "InsideOf"})
_NAMED = re.compile(r"(?:obj_name|handle_name)='([^']+)'")


def _handled(before: Keyframe, after: Keyframe) -> set[str]:
    handled = {a.args[0] for k in (before, after) for a in k.state if a.predicate in EFFECTOR}
    handled |= set(_NAMED.findall(after.action))
    held_handles = {a.args[0] for k in (before, after) for a in k.state if a.predicate in HOLDING}
    if any(name.endswith("_handle") for name in held_handles):
        handled |= {name for name, state in before.objects.items() if state.joint is not None}
    grown = True
    while grown:
        carried = {a.args[0] for a in before.state if a.predicate in SUPPORT and a.args[1] in handled}
        grown = not carried <= handled
        handled |= carried
    return handled


def _shift(before: Keyframe, after: Keyframe, name: str) -> tuple[float, float]:
    """How far an object moved, and how far its joint turned or slid (0 without a joint)."""
    a, b = before.objects[name], after.objects[name]
    joint = abs(b.joint - a.joint) if a.joint is not None and b.joint is not None else 0.0
    return math.dist(a.pos, b.pos), joint


def _pushing(before: Keyframe) -> bool:
    closed = any(a.predicate in CLOSED_ON_NOTHING for a in before.state)
    return closed and not any(a.predicate in HOLDING for a in before.state)


def side_effects(demo: Demonstration) -> tuple[str, ...]:
    """Every move of an object the action did not handle, and every achieved goal later undone."""
    found: list[str] = []
    achieved: dict[Atom, int] = {}
    first = demo.keyframes[0].state if demo.keyframes else frozenset()
    for before, after in zip(demo.keyframes, demo.keyframes[1:], strict=False):
        handled = _handled(before, after)
        moved = {}
        for name in after.objects:
            if name == "floor" or name not in before.objects:
                continue
            distance, joint = _shift(before, after, name)
            if distance > MOVE_TOLERANCE or joint > JOINT_TOLERANCE:
                moved[name] = (distance, joint)
        if moved and _pushing(before):
            handled.add(max(moved, key=lambda n: moved[n][0]))
        for name, (distance, joint) in sorted(moved.items()):
            if name not in handled:
                what = f"its joint by {joint:.3f}" if joint > JOINT_TOLERANCE else f"{distance:.3f} m"
                found.append(f"keyframe {after.index} ({after.action}): {name} moved {what}, not handled")
        for atom in after.state - before.state:
            if atom.predicate == "InsideOf" and atom not in first:
                achieved.setdefault(atom, after.index)
        for atom in before.state - after.state:
            if atom in achieved:
                found.append(f"keyframe {after.index} ({after.action}): undid {atom}, achieved at keyframe "
                             f"{achieved.pop(atom)}")
    return tuple(found)
