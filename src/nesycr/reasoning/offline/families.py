"""The two end-effector predicate families and the translation between them.

Both families have the same shape (a status pair, a "near" relation, a "hold" relation and
a marker atom), so every gripper action has a suction counterpart obtained by renaming its
predicates, and back. That is the offline reasoner's whole knowledge of embodiment.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from nesycr.embodiment import Embodiment
from nesycr.symbolic.atoms import Atom, Condition, Forall, Literal


@dataclass(frozen=True)
class Family:
    """The predicate names one end effector uses, by role."""

    embodiment: Embodiment
    free: str
    engaged: str
    near: str
    hold: str
    marker: str

    @property
    def status(self) -> frozenset[str]:
        return frozenset({self.free, self.engaged, self.marker})

    @property
    def names(self) -> frozenset[str]:
        return frozenset({self.free, self.engaged, self.near, self.hold, self.marker})


GRIPPER = Family(
    Embodiment.GRIPPER,
    "GripperOpen",
    "GripperClosed",
    "GripperSurrounding",
    "GripperHolding",
    "FingerGripper",
)
SUCTION = Family(
    Embodiment.SUCTION, "VacuumInactive", "VacuumActive", "VacuumAligned", "VacuumAttached", "VacuumSuction"
)
FAMILIES = (GRIPPER, SUCTION)

NEAR = frozenset({GRIPPER.near, SUCTION.near})
HOLD = frozenset({GRIPPER.hold, SUCTION.hold})
STATUS = GRIPPER.status | SUCTION.status
EFFECTOR = GRIPPER.names | SUCTION.names
PHYSICAL = frozenset({"OnTopOf", "InsideOf", "OverOf"})
OPENNESS = frozenset({"Open", "Closed"})


def family_of(embodiment: Embodiment) -> Family:
    return GRIPPER if embodiment is Embodiment.GRIPPER else SUCTION


def families_in(predicates: Iterable[str]) -> frozenset[Family]:
    """The families whose predicates occur among `predicates`."""
    names = set(predicates)
    return frozenset(f for f in FAMILIES if names & f.names)


def state_family(state: Iterable[Atom]) -> Family | None:
    """The family a state's end effector belongs to, from its status atoms; None if it has none."""
    found = families_in(a.predicate for a in state if a.predicate in STATUS)
    return next(iter(found)) if len(found) == 1 else None


def _mapping(source: Family, target: Family) -> dict[str, str]:
    return {
        source.free: target.free,
        source.engaged: target.engaged,
        source.near: target.near,
        source.hold: target.hold,
        source.marker: target.marker,
    }


def translate_atom(atom: Atom, target: Family) -> Atom:
    source = SUCTION if target is GRIPPER else GRIPPER
    name = _mapping(source, target).get(atom.predicate, atom.predicate)
    return Atom(name, atom.args)


def translate_literal(literal: Literal, target: Family) -> Literal:
    return Literal(translate_atom(literal.atom, target), literal.positive)


def translate_condition(condition: Condition, target: Family) -> Condition:
    if isinstance(condition, Forall):
        body = tuple(translate_literal(lit, target) for lit in condition.body)
        return Forall(condition.variable, condition.type_name, body)
    return translate_literal(condition, target)
