"""Relations read at rest: a relation between objects the robot is not moving does not flicker.

The robot moves an object's relations (`OnTopOf`, `InsideOf`, `OverOf`) by carrying it (in
the steps where it holds the object before or after) or by pushing it (with the open tool
around it before and after). A change in any other step is something else moving the
object, or a change in how it is read (a cup over it, a closed tool pushing it), and such a
change persists. So within a stretch between such steps, a reading that the keyframes around
it outvote (two on each side) was misread and is read as they say: one or two misreadings in
a row inside a rest are overruled (with 10% of the relations dropped at random, a relation is
missed in two keyframes in a row in about one demonstration in two), and a change that lasts
three keyframes is kept: it happened. The first keyframe of a stretch is judged by the two
after it (what an action set down), the very last keyframe of the demonstration by the two
before it (the scene at rest). And an object is above another without contact
(`OverOf`) only while the robot holds it: nothing else keeps it up.

On the 440 recorded reference demonstrations this changes 2 readings (affo_high episode 1,
seed 1), and no scenario's outcome; it keeps a
perturbed scene graph (the paper's Table 12: 10% of the relations removed, or wrong ones
added) from turning misreadings into operators.
"""

from __future__ import annotations

from collections.abc import Sequence

from nesycr.symbolic.atoms import Atom, State

RELATIONS = frozenset({"OnTopOf", "InsideOf", "OverOf"})
HOLDING = frozenset({"GripperHolding", "VacuumAttached"})
"""The effector atoms that name the object the robot carries."""
ENCLOSING = frozenset({"GripperSurrounding", "VacuumAligned"})
"""The effector atoms that name the object the open tool is around: around it before and after
a step, the tool may have pushed it (a sweep)."""


def _named(state: State, predicates: frozenset[str]) -> set[str]:
    return {a.args[0] for a in state if a.predicate in predicates and a.args}


def steady_relations(states: Sequence[State]) -> tuple[tuple[State, ...], int]:
    """The states with every flickering relation read as its neighbours say, and how many readings changed."""
    held = [_named(state, HOLDING) for state in states]
    around = [_named(state, ENCLOSING) for state in states]
    moved: list[set[str]] = [
        set(),
        *(held[k - 1] | held[k] | (around[k - 1] & around[k]) for k in range(1, len(states))),
    ]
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
        overruled: list[tuple[int, bool]] = []
        for low, high in zip([0, *cuts], [*cuts, len(states)], strict=True):
            overruled += [(low + k, v) for k, v in _steadied(values[low:high], at_end=high == len(states))]
        for k, value in overruled:
            if not (value and relation.predicate == "OverOf" and relation.args[0] not in held[k]):
                changed += _set(fixed[k], relation, value)
    return tuple(frozenset(state) for state in fixed), changed


WINDOW = 2
"""Keyframes on each side that judge a reading within a stretch."""


def _steadied(values: list[bool], *, at_end: bool) -> list[tuple[int, bool]]:
    """(position, value) for each reading of one stretch that the readings around it overrule.

    A reading is judged by the majority of the keyframes within `WINDOW` of it in its stretch
    (itself included; a tie keeps it): one or two misreadings in a row inside a rest are
    overruled, a change that lasts three keyframes is kept. The first keyframe is judged by the
    two after it, and the last one of a stretch only where the demonstration ends (the scene at
    rest): before a step that moves an object, it may show what that step's approach did.
    """
    n = len(values)
    if n < 3:
        return []
    out: list[tuple[int, bool]] = []
    for k in range(n if at_end else n - 1):
        around = values[max(0, k - WINDOW) : k + WINDOW + 1]
        agree = sum(v == values[k] for v in around)
        if 2 * agree < len(around):
            out.append((k, not values[k]))
    return out


def _set(state: set[Atom], atom: Atom, value: bool) -> int:
    if (atom in state) == value:
        return 0
    if value:
        state.add(atom)
    else:
        state.discard(atom)
    return 1
