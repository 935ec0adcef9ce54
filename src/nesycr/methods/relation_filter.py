"""Relations read at rest: a relation between objects the robot is not moving does not flicker.

Between two of the robot's actions on an object (reaching around it, holding it, attached
to it), the object's relations (`OnTopOf`, `InsideOf`, `OverOf`) can only change if
something else moves it, and such a change persists. So a
relation that is absent in one keyframe of such a stretch and present in the keyframes on
both sides of it (or present in one and absent around it) was misread, and is read as its
neighbours say. The first keyframe of a stretch is judged by the two after it (what an
action set down), the very last keyframe of the demonstration by the two before it (the
scene at rest). A change that lasts two keyframes or more is kept: it happened. And an
object is above another without contact (`OverOf`) only while the robot holds it: nothing
else keeps it up, so an `OverOf` of an object not held is a misreading too.

On the recorded demonstrations of the reference grid nothing flickers, so this changes
nothing there; it is what keeps a perturbed scene graph (the paper's Table 12: 10% of the
relations removed, or wrong ones added) from becoming operators of its own.
"""

from __future__ import annotations

from collections.abc import Sequence

from nesycr.symbolic.atoms import Atom, State

RELATIONS = frozenset({"OnTopOf", "InsideOf", "OverOf"})
ENCLOSING = frozenset({"GripperSurrounding", "VacuumAligned"})
"""The effector atoms that name the object the open tool is around."""
HOLDING = frozenset({"GripperHolding", "VacuumAttached"})
"""The effector atoms that name the object the robot carries."""


def _named(state: State, predicates: frozenset[str]) -> set[str]:
    return {a.args[0] for a in state if a.predicate in predicates and a.args}


def steady_relations(states: Sequence[State]) -> tuple[tuple[State, ...], int]:
    """The states with every flickering relation read as its neighbours say, and how many readings changed."""
    held = [_named(state, HOLDING) for state in states]
    enclosed = [_named(state, ENCLOSING) for state in states]
    handled = [h | e for h, e in zip(held, enclosed, strict=True)]
    moved: list[set[str]] = [set(), *(handled[k - 1] | handled[k] for k in range(1, len(states)))]
    relations = sorted({a for state in states for a in state if a.predicate in RELATIONS}, key=str)
    fixed = [set(state) for state in states]
    changed = 0
    for state, now, carried in zip(states, fixed, held, strict=True):
        for atom in state:
            if atom.predicate == "OverOf" and atom.args[0] not in carried:
                changed += _set(now, atom, False)
    for relation in relations:
        objects = set(relation.args)
        values = [relation in state for state in states]
        cuts = [k for k in range(1, len(states)) if objects & moved[k]]
        for low, high in zip([0, *cuts], [*cuts, len(states)], strict=True):
            for k, value in _steadied(values[low:high], at_end=high == len(states)):
                if not (value and relation.predicate == "OverOf" and relation.args[0] not in held[low + k]):
                    changed += _set(fixed[low + k], relation, value)
    return tuple(frozenset(state) for state in fixed), changed


def _steadied(values: list[bool], *, at_end: bool) -> list[tuple[int, bool]]:
    """(position, value) for each reading of one stretch that its neighbours overrule."""
    n = len(values)
    out: list[tuple[int, bool]] = []
    if n < 3:
        return out
    if values[1] == values[2] != values[0]:
        out.append((0, values[1]))
    for k in range(1, n - 1):
        if values[k - 1] == values[k + 1] != values[k]:
            out.append((k, values[k - 1]))
    if at_end and values[-2] == values[-3] != values[-1]:
        out.append((n - 1, values[-2]))
    return out


def _set(state: set[Atom], atom: Atom, value: bool) -> int:
    if (atom in state) == value:
        return 0
    if value:
        state.add(atom)
    else:
        state.discard(atom)
    return 1
