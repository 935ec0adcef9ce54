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

Across those stretches, a relation read in one keyframe only, between two that agree without
it (or missing from one keyframe between two that have it), is misread too, even where the
robot handles its objects: nothing the robot does makes an object rest on or in something for
one keyframe and leave it the next (a carried object is set down where it stays), so a fruit
read "inside" a cylinder while the robot carries it was not. A held object may meet for one
keyframe only what it comes from or goes to (over a box, or touching its floor, then let go
into it), and a loose one may pass over anything on its way. What is not loose hangs on a
joint and rests on, in and over nothing: a handle's relation is misread wherever it is read
(a lid or drawer keeps its own: the top drawer overhangs the bottom one's handle). A held
object is over one thing, the nearest below it: read over two, it is over the one it goes to
(or is over) in the keyframe after, failing that the one before. And a free object at rest
lies on or in something: read lying on nothing, its support was missed (`_rest_somewhere`).

On the 440 reference demonstrations as recorded at rest, this changes 20 readings in 8
(fruits read in and out of the hinged box while the arm works a drawer beside it, a fruit
read on the box's body at the moment it is grasped off the lid); it keeps a perturbed scene
graph (the paper's Table 12: 10% of the relations removed, or wrong ones added) from turning
misreadings into operators.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

from nesycr.symbolic.atoms import Atom, State

RELATIONS = frozenset({"OnTopOf", "InsideOf", "OverOf"})
RESTING = frozenset({"OnTopOf", "InsideOf"})
"""The relations that say what an object lies on or in."""
OPENNESS = frozenset({"Open", "Closed"})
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
    engaged = [h | a for h, a in zip(held, around, strict=True)]
    openable = {a.args[0] for state in states for a in state if a.predicate in OPENNESS}
    loose = _loose_objects(fixed, engaged, openable)
    changed += _rest_somewhere(fixed, engaged, loose)
    judged = [frozenset(state) for state in fixed]
    for relation in relations:
        subject, partner = relation.args[0], relation.args[-1]
        for k in range(1, len(states) - 1):
            was, read, then = (relation in judged[j] for j in (k - 1, k, k + 1))
            if was != then or read == was:
                continue
            met = _partners(judged[k - 1], subject) | _partners(judged[k + 1], subject)
            if subject in held[k] and (partner in met or (relation.predicate == "OverOf" and subject in loose)):
                continue
            changed += _set(fixed[k], relation, was)
    for k in range(len(states)):
        for obj in held[k]:
            over = [a for a in fixed[k] if a.predicate == "OverOf" and a.args[0] == obj]
            for j in (k + 1, k - 1):
                met = _partners(judged[j], obj) if 0 <= j < len(states) else set()
                if len(over) > 1 and any(a.args[1] in met for a in over):
                    changed += sum(_set(fixed[k], a, False) for a in over if a.args[1] not in met)
                    break
    hanging = {a.args[0] for state in fixed for a in state if a.predicate in RELATIONS} - set(loose) - openable
    for reading in fixed:
        for atom in [a for a in reading if a.predicate in RELATIONS and a.args[0] in hanging]:
            changed += _set(reading, atom, False)
    return tuple(frozenset(state) for state in fixed), changed


def _loose_objects(fixed: list[set[Atom]], engaged: list[set[str]], openable: set[str]) -> list[str]:
    """The objects read resting on or in something in most keyframes where the tool is not at them:
    what lies loose on the scene. Lids and drawers (`openable`) hang on their joints, and handles
    on them."""
    objects = {x for state in fixed for a in state for x in a.args}
    free = Counter(o for k in range(len(fixed)) for o in objects - engaged[k])
    rests = Counter(o for k, state in enumerate(fixed) for o in {a.args[0] for a in _supports(state)} - engaged[k])
    return sorted(o for o in rests if 2 * rests[o] > free[o] and o not in openable)


def _rest_somewhere(fixed: list[set[Atom]], engaged: list[set[str]], loose: Sequence[str]) -> int:
    """Give an object the tool neither holds nor is around, read resting on or in nothing, what it rested
    on in the nearest keyframe before where it was free too (where there is none, such as a run of
    misses from the first keyframe, the nearest after); how many readings that adds.

    A free object at rest lies on or in something, and stays where it is until something moves
    it: read on nothing, its support was missed (with 10% of the relations dropped, three or
    more keyframes in a row miss one in 76 of the 220 reference demonstrations, which no vote
    of neighbours mends). This holds for the `loose` objects; an object the tool holds or is
    around may be off its support, so it is left as read.
    """
    added = 0
    forward, backward = range(len(fixed)), range(len(fixed) - 1, -1, -1)
    for order, step in ((forward, -1), (backward, 1)):
        for k in order:
            for obj in loose:
                source = k + step
                if obj in engaged[k] or _supports(fixed[k], obj) or not 0 <= source < len(fixed):
                    continue
                if obj not in engaged[source]:
                    added += sum(_set(fixed[k], atom, True) for atom in _supports(fixed[source], obj))
    return added


def _supports(state: State | set[Atom], obj: str | None = None) -> list[Atom]:
    """What `obj` (or any object) rests on or in."""
    return [a for a in state if a.predicate in RESTING and (obj is None or a.args[0] == obj)]


def _partners(state: State, subject: str) -> set[str]:
    """What `subject` rests on, in or over in `state`."""
    return {a.args[-1] for a in state if a.predicate in RELATIONS and a.args[0] == subject}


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
