"""PDDL domains, problems and plan steps as our own frozen values.

They hold only what the symbolic tool executes (see `pddl_read` for the supported
fragment), are checked when built, and know nothing of the `pddl` library, so code that
only executes plans never imports it.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

from nesycr.errors import SymbolicError
from nesycr.symbolic.atoms import Condition, Forall, Literal, State, check_name, condition_literals, state_of
from nesycr.symbolic.execution import Typing
from nesycr.symbolic.operators import Operator, Parameter, Schema
from nesycr.symbolic.predicates import PredicateSet

ROOT_TYPE = "object"
THING = "thing"
"""The type our operators' `forall`s range over: every object, declared below `object`."""


@dataclass(frozen=True)
class Domain:
    """A PDDL domain in our types: lifted schemas over a typed predicate vocabulary.

    Every schema literal is checked against `predicates` when the domain is built, so a
    domain that names an unknown predicate or uses a wrong arity cannot exist.
    """

    name: str
    requirements: tuple[str, ...]
    types: tuple[tuple[str, str], ...]
    constants: tuple[tuple[str, str], ...]
    predicates: PredicateSet
    predicate_parameters: tuple[tuple[str, tuple[Parameter, ...]], ...]
    schemas: tuple[Schema, ...]

    def __post_init__(self) -> None:
        check_name(self.name, "domain name")
        for name, params in self.predicate_parameters:
            if len(params) != self.predicates[name].arity:
                raise SymbolicError(
                    f"domain {self.name}: predicate {name} declares {len(params)} parameter(s) but has arity "
                    f"{self.predicates[name].arity}; make predicate_parameters and predicates agree"
                )
        for schema in self.schemas:
            for condition in (*schema.preconditions, *schema.effects):
                for lit in condition_literals(condition):
                    self.predicates.check_atom(lit.atom)

    @property
    def type_parents(self) -> Mapping[str, str]:
        """Each declared type's parent (`object` at the root)."""
        return MappingProxyType(dict(self.types))

    def schema(self, name: str) -> Schema:
        """The schema called `name` (PDDL names are case-insensitive)."""
        for s in self.schemas:
            if s.name.lower() == name.lower():
                return s
        known = ", ".join(s.name for s in self.schemas)
        raise SymbolicError(f"domain {self.name} has no action {name!r} (actions: {known})")

    def is_subtype(self, type_name: str, ancestor: str) -> bool:
        """Whether `type_name` is `ancestor` or below it; every type is below `object`.

        The walk stops at a repeated type, so a cyclic type declaration cannot loop.
        """
        parents = self.type_parents
        seen: set[str] = set()
        current: str | None = type_name
        while current is not None and current not in seen:
            if current == ancestor:
                return True
            seen.add(current)
            current = parents.get(current)
        return ancestor == ROOT_TYPE


@dataclass(frozen=True)
class Problem:
    """A PDDL problem in our types: typed objects, the initial state and the goal conditions."""

    name: str
    domain_name: str
    requirements: tuple[str, ...]
    objects: tuple[tuple[str, str], ...]
    init: State
    goal: tuple[Condition, ...]

    def __post_init__(self) -> None:
        check_name(self.name, "problem name")
        object.__setattr__(self, "init", state_of(self.init))
        goal = tuple(self.goal)
        for condition in goal:
            if not isinstance(condition, (Literal, Forall)):
                raise SymbolicError(f"problem {self.name}: a goal is a Literal or Forall, got {condition!r}")
        object.__setattr__(self, "goal", goal)

    def object_types(self, domain: Domain) -> Mapping[str, str]:
        """Every object and domain constant with its declared type."""
        return MappingProxyType({**dict(domain.constants), **dict(self.objects)})

    def objects_by_type(self, domain: Domain) -> dict[str, frozenset[str]]:
        """Each type's members, subtypes included; `object` holds everything."""
        members = self.object_types(domain)
        types = {ROOT_TYPE, *(t for t, _ in domain.types), *members.values()}
        return {t: frozenset(o for o, ot in members.items() if domain.is_subtype(ot, t)) for t in types}

    def typing(self, domain: Domain) -> Typing:
        """The `Typing` that makes a forall range over exactly the objects PDDL would use."""
        by_type = self.objects_by_type(domain)
        return Typing(types=by_type, objects=by_type[ROOT_TYPE])


@dataclass(frozen=True, slots=True)
class PlanStep:
    """One `(action arg ...)` line of a plan; names are checked so that `str` reads back."""

    name: str
    args: tuple[str, ...]

    def __post_init__(self) -> None:
        check_name(self.name, "action name")
        args = tuple(self.args)
        for arg in args:
            check_name(arg, "object")
        object.__setattr__(self, "args", args)

    def __str__(self) -> str:
        return f"({' '.join((self.name, *self.args))})"


GROUND_REQUIREMENTS = (":strips", ":typing", ":negative-preconditions", ":universal-preconditions")


def operator_domain(
    name: str, operators: Sequence[Operator], objects: Sequence[str], predicates: PredicateSet
) -> Domain:
    """Ground operators as a PDDL domain: one action without parameters each, the objects as constants.

    A planner then searches exactly the actions given. Action names must differ without
    regard to case, as PDDL's do.
    """
    counts = Counter(op.name.lower() for op in operators)
    twice = sorted(n for n, c in counts.items() if c > 1)
    if twice:
        raise SymbolicError(f"domain {name}: several actions are called {', '.join(twice)} (PDDL names ignore case)")
    return Domain(
        name,
        GROUND_REQUIREMENTS,
        ((THING, ROOT_TYPE),),
        tuple((o, THING) for o in objects),
        predicates,
        tuple((p.name, tuple(Parameter(f"?a{i + 1}", THING) for i in range(p.arity))) for p in predicates),
        tuple(Schema(op.name, (), op.preconditions, op.effects, op.description) for op in operators),
    )
