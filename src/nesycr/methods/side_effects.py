"""Side effects in a demonstrated step: relations that changed between objects the action did not handle.

Every change between two keyframes would become an effect of the step's operator, so an object
the arm brushed teaches the world model that the action moves it. In the source of stress grid
24601's comb_high 1016, the push that closed a drawer knocked the orange off the hinged box's
lid; the world model learned that the push clears the lid, and in the target, where the push
missed the orange, the adapted procedure opened the lid with the orange still on it.

What a step handles, read off the states before and after it: what the tool holds or is around;
a lid or drawer whose openness changed; and, again and again, what rests on or in something
handled (it is carried along). A relation changed by the action involves a handled object. A
push (the tool closed on nothing: a sweep) moves whatever it meets, so it brushes nothing.
"""

from __future__ import annotations

from nesycr.methods.relation_filter import ENCLOSING, HOLDING, OPENNESS, RELATIONS, RESTING
from nesycr.symbolic.atoms import Atom, State

CLOSED_ON_NOTHING = frozenset({"GripperClosed", "VacuumActive"})
"""The tool's engaged status: with nothing held, the closed fingers or the active cup push."""


def handled(before: State, after: State) -> frozenset[str]:
    """The objects the step's action held, was around, opened or closed, and what rested on or in them."""
    objects = {a.args[0] for a in before | after if a.predicate in HOLDING | ENCLOSING and a.args}
    objects |= {a.args[0] for a in before ^ after if a.predicate in OPENNESS and a.args}
    resting = [a for a in before if a.predicate in RESTING]
    grown = True
    while grown:
        carried = {a.args[0] for a in resting if a.args[1] in objects}
        grown = not carried <= objects
        objects |= carried
    return frozenset(objects)


def brushed(before: State, after: State) -> frozenset[Atom]:
    """The relations that changed between objects the step's action did not handle."""
    if any(a.predicate in CLOSED_ON_NOTHING for a in before) and not any(a.predicate in HOLDING for a in before):
        return frozenset()
    touched = handled(before, after)
    return frozenset(a for a in before ^ after if a.predicate in RELATIONS and not touched & set(a.args))
