"""Breadth-first search over ground actions for a short sequence that makes literals true.

The search is exhaustive up to `max_depth` actions over a small pool of relevant objects,
with repeated states pruned, so the first answer is a shortest one and ties are broken by
the (renaming-invariant) order of the actions given.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Mapping, Sequence

from nesycr.reasoning.offline.naming import action_name
from nesycr.reasoning.offline.roles import Roles
from nesycr.symbolic.atoms import Literal, State
from nesycr.symbolic.execution import Typing, apply_effects, unmet_preconditions
from nesycr.symbolic.operators import Operator, Schema


def ground(
    schema: Schema,
    pools: Mapping[str, Sequence[str]],
    allowed: Callable[[Mapping[str, str]], bool] = lambda _: True,
) -> list[Operator]:
    """Every grounding of `schema` over the ordered pools, with distinct objects, named by what it does."""
    choices = [pools.get(p.type_name, ()) for p in schema.parameters]
    out: list[Operator] = []
    for values in itertools.product(*choices):
        if len(set(values)) != len(values):
            continue
        binding = {p.name: v for p, v in zip(schema.parameters, values, strict=True)}
        if not allowed(binding):
            continue
        op = schema.ground(binding)
        out.append(
            Operator(
                action_name(op.preconditions, op.effects), op.preconditions, op.effects, schema.description
            )
        )
    return out


def typed_pools(roles: Roles, pool: Iterable[str]) -> dict[str, list[str]]:
    """Each type's members within `pool`, surfaces first, then in object-list order."""
    members = set(pool)
    return {t: roles.prefer_surfaces(objs & members) for t, objs in roles.types().items()}


def holds(literals: Iterable[Literal], state: State) -> bool:
    return all((lit.atom in state) == lit.positive for lit in literals)


def breadth_first(
    start: State,
    goal: Sequence[Literal],
    actions: Sequence[Operator],
    max_depth: int,
    typing: Typing,
    accept: Callable[[State, tuple[Operator, ...]], bool] = lambda _s, _p: True,
    max_states: int = 20000,
) -> tuple[Operator, ...] | None:
    """The first shortest sequence reaching a state where `goal` holds and `accept` agrees."""
    frontier: list[tuple[State, tuple[Operator, ...]]] = [(start, ())]
    seen = {start}
    for _ in range(max_depth):
        following: list[tuple[State, tuple[Operator, ...]]] = []
        for state, path in frontier:
            for op in actions:
                if unmet_preconditions(state, op, typing):
                    continue
                successor = apply_effects(state, op)
                if successor in seen:
                    continue
                seen.add(successor)
                extended = (*path, op)
                if holds(goal, successor) and accept(successor, extended):
                    return extended
                following.append((successor, extended))
                if len(seen) > max_states:
                    return None
        frontier = following
    return None
