"""Lift demonstrated operators into schemas the repair search can reuse on other objects.

Only objects the action moves or sets down on (roles `movable` and `support`) become
typed variables; lids, drawers, handles and containers stay constants, because which
handle opens which lid, or which lid covers which box, is known for the demonstrated
objects only. Variables are typed by role, never by name; an object the step pushes (moves
without the robot holding it) is typed `pushed`, so a demonstrated sweep is never reused to
shove an object the demonstration only carried.
"""

from __future__ import annotations

from collections.abc import Iterable

from nesycr.reasoning.offline.roles import Roles, operator_changes, pushed_in
from nesycr.symbolic.operators import Operator, Parameter, Schema

LIFTED_ROLES = frozenset({"movable", "support"})


def lift(operator: Operator, roles: Roles, index: int = 0) -> Schema:
    objects = list(dict.fromkeys(a for e in operator.effects for a in e.atom.args))
    lifted = [o for o in objects if roles.primary_type(o) in LIFTED_ROLES]
    binding = {o: f"?x{i + 1}" for i, o in enumerate(lifted)}
    (change,) = operator_changes([operator])
    pushed = pushed_in(change)
    parameters = tuple(
        Parameter(binding[o], "pushed" if o in pushed and roles.primary_type(o) == "movable" else roles.primary_type(o))
        for o in lifted
    )
    return Schema(
        f"Demonstrated{index}",
        parameters,
        tuple(c.substitute(binding) for c in operator.preconditions),
        tuple(e.substitute(binding) for e in operator.effects),
        f"lifted from the demonstrated step {operator.name}",
    )


def lift_all(operators: Iterable[Operator], roles: Roles) -> tuple[Schema, ...]:
    """One schema per distinct lifted form, in demonstration order."""
    seen: set[tuple[object, ...]] = set()
    out: list[Schema] = []
    for i, op in enumerate(operators):
        schema = lift(op, roles, i)
        key = (schema.parameters, frozenset(schema.preconditions), frozenset(schema.effects))
        if key not in seen:
            seen.add(key)
            out.append(schema)
    return tuple(out)
