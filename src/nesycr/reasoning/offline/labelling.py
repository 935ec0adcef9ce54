"""Name one demonstrated transition as an operator: its effects and its necessary preconditions.

Effects are exactly the state difference. Preconditions are what must hold for that change
to be possible at all, chosen by rule rather than copied from the whole state:

* every atom the action deletes held before, and no atom it adds did (effect consistency),
  except that leaving an object the tool enclosed is a side effect, not a prerequisite;
* the end effector's status and marker atoms (open/closed, active/inactive, which tool);
* whatever the end effector holds, and what it encloses when that object is involved;
* an action that brings the tool to an object while it is at no object says so (the
  motion to a handle leaves no atom of its own, so it is merged into the grasp);
* an action done with an empty hand needs the hand empty (opening the fingers to push a
  piece is not opening them on a held cube);
* nothing rests on an object the action grasps, encloses, moves, opens or closes;
* putting something into a container needs that container, and any lid or drawer the
  demonstration opened just before or closed just after filling it, not closed.

Every precondition chosen holds in the state before, so the operator verifies by construction.
"""

from __future__ import annotations

from collections.abc import Sequence

from nesycr.errors import ReasonerError
from nesycr.reasoning.offline.families import (
    GRIPPER,
    HOLD,
    NEAR,
    OPENNESS,
    PHYSICAL,
    STATUS,
    SUCTION,
    state_family,
)
from nesycr.reasoning.offline.naming import action_name
from nesycr.reasoning.offline.roles import Roles, closers, state_changes
from nesycr.symbolic.atoms import Atom, Condition, Forall, Literal, State
from nesycr.symbolic.operators import Operator

CLEAR_VARIABLE = "?o"
NEAR_OF = {
    GRIPPER.near: GRIPPER.near,
    GRIPPER.hold: GRIPPER.near,
    SUCTION.near: SUCTION.near,
    SUCTION.hold: SUCTION.near,
}


def nothing_on(obj: str) -> Forall:
    """(forall (?o - thing) (not (OnTopOf ?o obj))): nothing rests on `obj`."""
    return Forall(CLEAR_VARIABLE, "thing", (Literal(Atom("OnTopOf", (CLEAR_VARIABLE, obj)), False),))


def free_of(relation: str) -> Forall:
    """(forall (?o - thing) (not (relation ?o))): the tool encloses, or holds, nothing."""
    return Forall(CLEAR_VARIABLE, "thing", (Literal(Atom(relation, (CLEAR_VARIABLE,)), False),))


def literal_key(roles: Roles, literal: Literal) -> tuple[object, ...]:
    """A renaming-invariant order: predicate, then the arguments' positions in the object list."""
    return (not literal.positive, literal.atom.predicate, tuple(roles.rank(a) for a in literal.atom.args))


def condition_key(roles: Roles, condition: Condition) -> tuple[object, ...]:
    if isinstance(condition, Forall):
        return (1, *literal_key(roles, condition.body[0]))
    return (0, *literal_key(roles, condition))


def acted_on(added: frozenset[Atom], removed: frozenset[Atom]) -> set[str]:
    """Objects the action grasps, encloses, moves, opens or closes."""
    out = {a.args[0] for a in added if a.predicate in NEAR | HOLD}
    out |= {a.args[0] for a in added | removed if a.predicate in PHYSICAL | OPENNESS and a.args}
    return out


def _left_behind(atom: Atom, changed: frozenset[Atom]) -> bool:
    """The tool stopped enclosing an object that nothing else in the step concerns.

    Going to the next object ends the alignment with the last one as a side effect; that
    last object is not a prerequisite of the move, so it is deleted but not required.
    """
    return atom.predicate in NEAR and not any(other != atom and atom.args[0] in other.args for other in changed)


def own_changes(before: State, after: State, roles: Roles) -> State:
    """The atoms of before -> after that the robot's own action changed.

    Those are the end effector's atoms, every relation of an object the tool holds or
    encloses before or after the step, and the openness of a lid or drawer while the tool
    holds a handle. The rest (a fruit that rolled, a lid that sagged or was knocked) settled
    or was brushed: a side effect.
    """
    changed = (after - before) | (before - after)
    effector = {a for a in before | after if a.predicate in NEAR | HOLD}
    subjects = {a.args[0] for a in effector}
    on_handle = bool(subjects & roles.handle)
    return frozenset(
        atom
        for atom in changed
        if not atom.args
        or atom.predicate in NEAR | HOLD | STATUS
        or subjects & set(atom.args)
        or (on_handle and atom.predicate in OPENNESS)
    )


def label(
    before: State,
    after: State,
    roles: Roles,
    demonstration: Sequence[State] = (),
    *,
    own_action_only: bool = False,
) -> Operator:
    """The operator for before -> after; with `own_action_only`, side effects are left out of it."""
    if own_action_only:
        own = own_changes(before, after, roles)
        after = (before - own) | (after & own)
    added, removed = after - before, before - after
    if not added and not removed:
        raise ReasonerError(
            "the transition changes no atom the robot's action brings about, so no operator can describe "
            "it (effects may never be empty); merge it with its neighbour"
            if own_action_only
            else "the transition changes no atom, so no operator can describe it (effects may never be empty); "
            "drop no-change keyframes before labelling"
        )
    involved = {x for a in added | removed for x in a.args}
    pre: set[Condition] = {Literal(a) for a in removed if not _left_behind(a, added | removed)}
    pre.update(Literal(a, False) for a in added)
    for atom in before - removed:
        if atom.predicate in STATUS or atom.predicate in HOLD or (atom.predicate in NEAR and atom.args[0] in involved):
            pre.add(Literal(atom))
    if not any(a.predicate in NEAR for a in before):
        for atom in added:
            if atom.predicate in NEAR | HOLD:
                pre.add(free_of(NEAR_OF[atom.predicate]))
    family = state_family(before)
    if family is not None and not any(a.predicate in HOLD for a in before):
        pre.add(free_of(family.hold))
    for obj in acted_on(added, removed):
        if not any(a.predicate == "OnTopOf" and a.args[1] == obj for a in before):
            pre.add(nothing_on(obj))
    changes = state_changes(demonstration)
    for atom in added:
        if atom.predicate != "InsideOf":
            continue
        container = atom.args[1]
        lids = closers(changes, container) | ({container} & roles.openable)
        for lid in lids:
            closed = Atom("Closed", (lid,))
            if closed not in before:
                pre.add(Literal(closed, False))
    effects = sorted(
        [*(Literal(a, False) for a in removed), *(Literal(a) for a in added)],
        key=lambda lit: literal_key(roles, lit),
    )
    preconditions = sorted(pre, key=lambda c: condition_key(roles, c))
    return Operator(
        action_name(preconditions, effects),
        tuple(preconditions),
        tuple(effects),
        description=f"demonstrated step: {', '.join(str(e) for e in effects)}",
    )
