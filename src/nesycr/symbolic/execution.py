"""Forward execution with precondition checks (the paper's Algorithm 1) and rollouts."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType
from typing import cast

from nesycr.errors import SymbolicError
from nesycr.symbolic.atoms import Atom, Condition, Forall, Literal, State, objects_of
from nesycr.symbolic.operators import Operator

UNIVERSAL_TYPES = frozenset({"thing", "object"})


@dataclass(frozen=True)
class Typing:
    """Which objects a `forall` ranges over.

    The universe of a check is the objects named in the state and the operator, plus
    `objects`; a type in `types` ranges over its members that are in that universe, and
    `thing`/`object` over the whole universe. Any other type is an error, never vacuous.
    """

    types: Mapping[str, frozenset[str]] = field(default_factory=dict)
    objects: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        # Copied and frozen, so that a caller changing its own dict or sets later cannot change this typing.
        object.__setattr__(self, "types", MappingProxyType({t: frozenset(m) for t, m in self.types.items()}))
        object.__setattr__(self, "objects", frozenset(self.objects))

    def members(self, type_name: str, universe: frozenset[str]) -> frozenset[str]:
        """The objects of `type_name` within `universe`; an undeclared type is an error, never empty."""
        if type_name in self.types:
            return self.types[type_name] & universe
        if type_name in UNIVERSAL_TYPES:
            return universe
        known = ", ".join(sorted({*self.types, *UNIVERSAL_TYPES}))
        raise SymbolicError(f"forall over unknown type {type_name!r} (known types: {known})")


DEFAULT_TYPING = Typing()


def ground_conditions(
    conditions: Iterable[Condition],
    state: AbstractSet[Atom],
    typing: Typing = DEFAULT_TYPING,
    extra_objects: Iterable[str] = (),
) -> tuple[Literal, ...]:
    """The conditions as ground literals, each forall expanded over the current universe."""
    conditions = tuple(conditions)
    if not any(isinstance(c, Forall) for c in conditions):
        return cast(tuple[Literal, ...], conditions)
    universe = objects_of(state) | typing.objects | frozenset(extra_objects)
    out: list[Literal] = []
    for c in conditions:
        if isinstance(c, Forall):
            out.extend(c.expand(typing.members(c.type_name, universe)))
        else:
            out.append(c)
    return tuple(out)


def violations(
    state: AbstractSet[Atom],
    conditions: Sequence[Condition],
    typing: Typing = DEFAULT_TYPING,
    extra_objects: Iterable[str] = (),
) -> tuple[Literal, ...]:
    """The ground literals among `conditions` that do not hold in `state`, in order, once each."""
    ground = ground_conditions(conditions, state, typing, extra_objects)
    failing = [lit for lit in ground if (lit.atom in state) != lit.positive]
    return tuple(dict.fromkeys(failing))


def _holds_without_grounding(state: AbstractSet[Atom], operator: Operator) -> bool:
    """The fast path: an operator with no forall holds by two set operations, no literal list built."""
    return (
        not operator.quantified_preconditions
        and operator.positive_preconditions <= state
        and operator.negative_preconditions.isdisjoint(state)
    )


def unmet_preconditions(state: State, operator: Operator, typing: Typing = DEFAULT_TYPING) -> tuple[Literal, ...]:
    """pre(a) \\ s of Algorithm 1, with negative literals and foralls."""
    if _holds_without_grounding(state, operator):
        return ()
    return violations(state, operator.preconditions, typing, operator.objects)


def apply_effects(state: State, operator: Operator) -> State:
    """(s \\ del(a)) ∪ add(a), with no precondition check."""
    return (state - operator.delete) | operator.add


def execute(
    state: State, operator: Operator, typing: Typing = DEFAULT_TYPING
) -> tuple[State | None, tuple[Literal, ...]]:
    """SYMBOLICEXECUTE: (successor, ()) when the preconditions hold, else (None, violated)."""
    violated = unmet_preconditions(state, operator, typing)
    if violated:
        return None, violated
    return apply_effects(state, operator), ()


@dataclass(frozen=True)
class Verification:
    """SYMBOLICVERIFY's answer: PASS with the successor state, or FAIL with the violated literals."""

    passed: bool
    state: State | None
    violated: tuple[Literal, ...] = ()

    def __post_init__(self) -> None:
        if self.passed and (self.state is None or self.violated):
            raise SymbolicError("a passed verification has a successor state and no violated literals")
        if not self.passed and (self.state is not None or not self.violated):
            raise SymbolicError("a failed verification has no successor state and at least one violated literal")

    def __bool__(self) -> bool:
        return self.passed


def verify(state: State, operator: Operator, typing: Typing = DEFAULT_TYPING) -> Verification:
    """SYMBOLICVERIFY of Algorithm 1: `execute`'s answer as one value that is truthy on PASS."""
    successor, violated = execute(state, operator, typing)
    if successor is None:
        return Verification(False, None, violated)
    return Verification(True, successor, ())


@dataclass(frozen=True)
class Rollout:
    """A procedure run forward from a state until it ends or an action's preconditions fail.

    Only the state reached is stored; `states` replays the executed prefix on first use, so a
    rollout costs O(|preconditions| + |effects|) per action instead of a state copy per action.
    """

    initial: State
    procedure: tuple[Operator, ...]
    failed_index: int | None
    violated: tuple[Literal, ...]
    goal: tuple[Condition, ...]
    unmet_goal: tuple[Literal, ...]
    reached: State

    def __post_init__(self) -> None:
        if self.failed_index is not None and not 0 <= self.failed_index < len(self.procedure):
            raise SymbolicError(
                f"rollout failed_index {self.failed_index} is outside its {len(self.procedure)}-action procedure"
            )
        if (self.failed_index is None) != (not self.violated):
            raise SymbolicError("a rollout names violated literals exactly when an action failed (failed_index)")

    @cached_property
    def states(self) -> tuple[State, ...]:
        """s0 .. the state reached: the initial state and the state after each executed action."""
        out = [self.initial]
        for op in self.executed:
            out.append(apply_effects(out[-1], op))
        return tuple(out)

    @property
    def executed(self) -> tuple[Operator, ...]:
        end = len(self.procedure) if self.failed_index is None else self.failed_index
        return self.procedure[:end]

    @property
    def failed(self) -> Operator | None:
        return None if self.failed_index is None else self.procedure[self.failed_index]

    @property
    def remaining(self) -> tuple[Operator, ...]:
        return () if self.failed_index is None else self.procedure[self.failed_index + 1 :]

    @property
    def state(self) -> State:
        """The state reached: after the whole procedure, or just before the failing action."""
        return self.reached

    @property
    def valid(self) -> bool:
        """Every action's preconditions held in turn."""
        return self.failed_index is None

    @property
    def goal_satisfied(self) -> bool:
        """The goal holds in the state reached and every action ran: a goal met halfway does not count."""
        return self.valid and not self.unmet_goal

    @property
    def success(self) -> bool:
        """Every action ran and the goal holds (the same as `goal_satisfied`, kept for readability)."""
        return self.goal_satisfied


def rollout(
    state: State,
    procedure: Sequence[Operator],
    goal: Sequence[Condition] = (),
    typing: Typing = DEFAULT_TYPING,
) -> Rollout:
    """Execute `procedure` from `state`, stopping at the first action whose preconditions fail.

    The goal is checked in the state reached; on a failed rollout `unmet_goal` still says which
    goal literals do not hold there, which helps a reasoner see how far it is from done.
    The loop updates one mutable set in place; the frozen state is built once, at the end.
    """
    procedure = tuple(procedure)
    current = set(state)
    failed_index: int | None = None
    violated: tuple[Literal, ...] = ()
    for i, op in enumerate(procedure):
        if not _holds_without_grounding(current, op):
            violated = violations(current, op.preconditions, typing, op.objects)
            if violated:
                failed_index = i
                break
        current.difference_update(op.delete)
        current.update(op.add)
    reached = frozenset(current)
    goal = tuple(goal)
    unmet = violations(reached, goal, typing) if goal else ()
    return Rollout(state, procedure, failed_index, violated, goal, unmet, reached)


def state_difference(before: State, after: State) -> tuple[frozenset[Atom], frozenset[Atom]]:
    """(added, removed) atoms from `before` to `after`."""
    return after - before, before - after
