"""Breadth-first search over ground actions for a short sequence that makes literals true.

The search is exhaustive up to `max_depth` actions over a small pool of relevant objects,
with repeated states pruned, so the first answer is a shortest one and ties are broken by
the (renaming-invariant) order of the actions given.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import TYPE_CHECKING

from nesycr.reasoning.offline.families import HOLD
from nesycr.reasoning.offline.naming import action_name
from nesycr.reasoning.offline.roles import Roles
from nesycr.symbolic.atoms import Literal, State
from nesycr.symbolic.execution import UNIVERSAL_TYPES, Typing, apply_effects, unmet_preconditions
from nesycr.symbolic.operators import Operator, Schema

if TYPE_CHECKING:
    from nesycr.reasoning.offline.library import LibraryEntry

DEFAULT_EFFORT = 50_000
"""States one repair request may generate over all its searches (about a second or two)."""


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
            Operator(action_name(op.preconditions, op.effects), op.preconditions, op.effects, schema.description)
        )
    return out


def ground_library(
    entries: Iterable[LibraryEntry], roles: Roles, pools: Mapping[str, Sequence[str]]
) -> list[Operator]:
    """Every library schema ground over the pools, a handle only with the lid or drawer it moves."""
    out: list[Operator] = []
    for entry in entries:
        links = entry.links

        def linked(binding: Mapping[str, str], links: tuple[tuple[str, str], ...] = links) -> bool:
            return all(roles.handle_of.get(binding[h]) == binding[z] for h, z in links)

        out.extend(ground(entry.schema, pools, linked))
    return out


def distinct(actions: Iterable[Operator]) -> list[Operator]:
    """The first of each set of actions with the same preconditions and effects, in order."""
    seen: set[tuple[object, ...]] = set()
    out: list[Operator] = []
    for op in actions:
        key = (frozenset(op.preconditions), frozenset(op.effects))
        if key not in seen:
            seen.add(key)
            out.append(op)
    return out


def typed_pools(roles: Roles, pool: Iterable[str]) -> dict[str, list[str]]:
    """Each type's members within `pool`, surfaces first, then in object-list order."""
    members = set(pool)
    return {t: roles.prefer_surfaces(objs & members) for t, objs in roles.types().items()}


def holds(literals: Iterable[Literal], state: State) -> bool:
    return all((lit.atom in state) == lit.positive for lit in literals)


class Check:
    """An operator's preconditions compiled for repeated checks against many states.

    A `forall` over `thing` whose body is one negative literal holds exactly when no atom
    of the state matches the body with the variable as a wildcard (every object in a state
    atom is in the universe), so it is checked by scanning the state's atoms of that
    predicate instead of expanding over every object. Anything else falls back to
    `unmet_preconditions`.
    """

    __slots__ = ("fallback", "lets_go", "negative", "operator", "patterns", "positive")

    def __init__(self, operator: Operator) -> None:
        self.operator = operator
        self.lets_go = frozenset(a.args[0] for a in operator.delete if a.predicate in HOLD and a.args) | frozenset(
            a.args[0] for a in operator.add if a.predicate == "OverOf"
        )
        """The objects this action may leave over something with nothing holding them."""
        self.positive = operator.positive_preconditions
        self.negative = operator.negative_preconditions
        patterns: list[tuple[str, tuple[str | None, ...]]] = []
        fallback = False
        for c in operator.quantified_preconditions:
            body = c.body
            if c.type_name in UNIVERSAL_TYPES and len(body) == 1 and not body[0].positive:
                args = tuple(None if a == c.variable else a for a in body[0].atom.args)
                patterns.append((body[0].atom.predicate, args))
            else:
                fallback = True
        self.patterns = tuple(patterns)
        self.fallback = fallback

    def holds(self, state: State, index: Mapping[str, list[tuple[str, ...]]], typing: Typing) -> bool:
        if not self.positive <= state or not self.negative.isdisjoint(state):
            return False
        for predicate, pattern in self.patterns:
            for args in index.get(predicate, ()):
                if all(p is None or p == a for p, a in zip(pattern, args, strict=False)):
                    return False
        return not (self.fallback and unmet_preconditions(state, self.operator, typing))


def adrift(state: State, objects: Iterable[str] | None = None) -> frozenset[str]:
    """The objects (of `objects`, or all) over something with no tool holding them: in the air.

    Symbolically a release may leave the object only `OverOf` where it was carried, though
    physically it falls onto whatever is below: a fruit let go over the closed lid rests on
    the lid, and opening the lid then flings it. So the search never lets an object go adrift.
    """
    wanted = None if objects is None else set(objects)
    over = {a.args[0] for a in state if a.predicate == "OverOf" and (wanted is None or a.args[0] in wanted)}
    if not over:
        return frozenset()
    held = {a.args[0] for a in state if a.predicate in HOLD and a.args}
    return frozenset(over - held)


def index_state(state: State) -> dict[str, list[tuple[str, ...]]]:
    out: dict[str, list[tuple[str, ...]]] = {}
    for atom in state:
        out.setdefault(atom.predicate, []).append(atom.args)
    return out


class Effort:
    """How many more states the searches of one request may generate, shared by all of them."""

    __slots__ = ("left", "limit")

    def __init__(self, limit: int) -> None:
        self.limit = limit
        self.left = limit

    @property
    def spent(self) -> bool:
        return self.left <= 0


def breadth_first(
    start: State,
    goal: Sequence[Literal],
    actions: Sequence[Operator],
    max_depth: int,
    typing: Typing,
    accept: Callable[[State, tuple[Operator, ...]], bool] = lambda _s, _p: True,
    effort: Effort | None = None,
) -> tuple[Operator, ...] | None:
    """The first shortest sequence reaching a state where `goal` holds and `accept` agrees.

    Gives up (None) once `effort` is spent, which bounds the work of one request.
    """
    effort = effort if effort is not None else Effort(DEFAULT_EFFORT)
    if effort.spent:
        return None
    checks = [Check(op) for op in actions]
    already = adrift(start)
    frontier: list[tuple[State, tuple[Operator, ...]]] = [(start, ())]
    seen = {start}
    for _ in range(max_depth):
        following: list[tuple[State, tuple[Operator, ...]]] = []
        for state, path in frontier:
            index = index_state(state)
            for check in checks:
                if not check.holds(state, index, typing):
                    continue
                successor = apply_effects(state, check.operator)
                if successor in seen:
                    continue
                if check.lets_go and not adrift(successor, check.lets_go) <= already:
                    continue
                seen.add(successor)
                effort.left -= 1
                extended = (*path, check.operator)
                if holds(goal, successor) and accept(successor, extended):
                    return extended
                following.append((successor, extended))
                if effort.spent:
                    return None
        frontier = following
    return None
