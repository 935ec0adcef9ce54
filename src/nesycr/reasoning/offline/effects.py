"""Reading an operator's effects as the offline code writer does: who moves, where to, what is a handle."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from nesycr.embodiment import Embodiment
from nesycr.errors import ReasonerError
from nesycr.reasoning.offline.families import OPENNESS, PHYSICAL, Family, family_of
from nesycr.symbolic.atoms import Atom
from nesycr.symbolic.operators import Operator


def arguments(atoms: Iterable[Atom], predicate: str, first: str | None = None) -> list[str]:
    """The arguments of `predicate` atoms: the first one, or the second for those whose first is `first`."""
    if first is None:
        return sorted({a.args[0] for a in atoms if a.predicate == predicate and a.args})
    return sorted({a.args[1] for a in atoms if a.predicate == predicate and a.args[0] == first})


def relates(relations: Iterable[Atom], obj: str) -> bool:
    return any(a.predicate in PHYSICAL and a.args[0] == obj for a in relations)


def leaves_support(op: Operator, obj: str) -> bool:
    """Whether the operator takes `obj` off what it rested on or was inside."""
    return any(a.predicate in ("OnTopOf", "InsideOf") and a.args[0] == obj for a in op.delete)


def drags_into(op: Operator, obj: str) -> bool:
    """A push or drag: `obj` goes from resting on something straight into a container, never lifted."""
    into = arguments(op.add, "InsideOf", first=obj)
    left = arguments(op.delete, "OnTopOf", first=obj)
    over = arguments(op.add, "OverOf", first=obj)
    return bool(into and left and not over)


def goal_of(op: Operator, obj: str, relations: Sequence[Atom], *, allow_over: bool) -> str:
    order = ("InsideOf", "OnTopOf", "OverOf") if allow_over else ("InsideOf", "OnTopOf")
    for predicate in order:
        goals = sorted(a.args[1] for a in relations if a.predicate == predicate and a.args[0] == obj)
        if len(goals) > 1:
            places = " and ".join(goals)
            raise ReasonerError(f"operator {op.name}: it puts {obj} {predicate} {places} at once")
        if goals:
            return goals[0]
    found = " ".join(str(a) for a in relations) or "none"
    raise ReasonerError(
        f"operator {op.name}: {obj} is not held, so it can only be pushed into or onto something, "
        f"but the effects on it are {found}"
    )


def handles_of(procedure: Sequence[Operator], family: Family) -> frozenset[str]:
    """Objects held (or, failing that, approached) while an operator opened or closed something.

    An object that rests on, in or over anything is free, not a handle (its joint carries a
    handle): a fruit held while a lid was knocked shut did not shut it.
    """
    free = {
        a.args[0]
        for op in procedure
        for a in (*op.add, *op.delete, *op.positive_preconditions)
        if a.predicate in ("OnTopOf", "InsideOf", "OverOf")
    }
    held: str | None = None
    near: str | None = None
    found: set[str] = set()
    for op in procedure:
        near = next(iter(arguments(op.add, family.near)), near)
        held = next(iter(arguments(op.add, family.hold)), held)
        if any(a.predicate in OPENNESS for a in op.add):
            if held is not None:
                if held not in free:
                    found.add(held)
            elif near is not None:
                found.add(near)
        if arguments(op.delete, family.hold) or Atom(family.free) in op.add:
            held = None
    return frozenset(found)


def check_effects(op: Operator, embodiment: Embodiment, objects: Sequence[str]) -> None:
    """Refuse an effect the writer cannot turn into calls for `embodiment`, naming the operator and why."""
    family = family_of(embodiment)
    other = family_of(embodiment.other)
    known = family.names | PHYSICAL | OPENNESS
    for literal in op.effects:
        atom = literal.atom
        if atom.predicate in (family.marker, other.marker):
            raise ReasonerError(f"operator {op.name}: effect {literal} changes the end effector itself")
        if atom.predicate in other.names:
            raise ReasonerError(
                f"operator {op.name}: effect {literal} belongs to the {other.embodiment.value} robot but "
                f"the target is the {embodiment.value} robot; adapt the procedure to it first"
            )
        if atom.predicate not in known:
            raise ReasonerError(
                f"operator {op.name}: effect {literal} uses the predicate {atom.predicate}, which the "
                "code writer cannot turn into a motion"
            )
        unknown = [a for a in atom.args if objects and a not in objects]
        if unknown:
            raise ReasonerError(
                f"operator {op.name}: effect {literal} names {unknown[0]!r}, which is not among the "
                f"objects of the request ({', '.join(objects)})"
            )
