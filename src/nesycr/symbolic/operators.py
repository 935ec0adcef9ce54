"""Operators: ground actions with preconditions and add/delete effects, and lifted schemas.

Effects follow Algorithm 1 and PDDL: s' = (s - del) | add, so an atom both deleted and
added ends up true.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

from nesycr.errors import SymbolicError
from nesycr.symbolic.atoms import Atom, Condition, Forall, Literal, check_name, condition_literals, is_variable


def _free_variables(conditions: Iterable[Condition], effects: Iterable[Literal]) -> set[str]:
    """Variables not bound by a forall: an operator must have none, a schema only its parameters."""
    names: set[str] = set()
    for c in (*conditions, *effects):
        bound = c.variable if isinstance(c, Forall) else None
        names.update(a for lit in condition_literals(c) for a in lit.atom.args if is_variable(a) and a != bound)
    return names


def _conditions(values: Iterable[Condition]) -> tuple[Condition, ...]:
    out = tuple(values)
    for c in out:
        if not isinstance(c, (Literal, Forall)):
            raise SymbolicError(f"a precondition is a Literal or Forall, got {c!r}")
    return out


def _effects(values: Iterable[Literal]) -> tuple[Literal, ...]:
    out = tuple(values)
    for e in out:
        if not isinstance(e, Literal):
            raise SymbolicError(f"an effect is a Literal, got {e!r}")
    return out


@dataclass(frozen=True)
class Operator:
    """A ground action: everything it needs and everything it changes, over named objects."""

    name: str
    preconditions: tuple[Condition, ...] = ()
    effects: tuple[Literal, ...] = ()
    description: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        check_name(self.name, "action name")
        pre = _conditions(self.preconditions)
        eff = _effects(self.effects)
        free = _free_variables(pre, eff)
        if free:
            raise SymbolicError(
                f"operator {self.name} is not ground: {', '.join(sorted(free))} unbound; "
                "ground it from a Schema or name the objects"
            )
        object.__setattr__(self, "preconditions", pre)
        object.__setattr__(self, "effects", eff)

    @cached_property
    def positive_preconditions(self) -> frozenset[Atom]:
        return frozenset(c.atom for c in self.preconditions if isinstance(c, Literal) and c.positive)

    @cached_property
    def negative_preconditions(self) -> frozenset[Atom]:
        return frozenset(c.atom for c in self.preconditions if isinstance(c, Literal) and not c.positive)

    @cached_property
    def quantified_preconditions(self) -> tuple[Forall, ...]:
        return tuple(c for c in self.preconditions if isinstance(c, Forall))

    @cached_property
    def add(self) -> frozenset[Atom]:
        return frozenset(e.atom for e in self.effects if e.positive)

    @cached_property
    def delete(self) -> frozenset[Atom]:
        return frozenset(e.atom for e in self.effects if not e.positive)

    @cached_property
    def objects(self) -> frozenset[str]:
        """Objects named anywhere in the operator (forall variables aside)."""
        return frozenset(
            a
            for c in (*self.preconditions, *self.effects)
            for lit in condition_literals(c)
            for a in lit.atom.args
            if not is_variable(a)
        )

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True, slots=True)
class Parameter:
    """A schema's typed variable; the default type `thing` ranges over every object."""

    name: str
    type_name: str = "thing"

    def __post_init__(self) -> None:
        if not is_variable(self.name):
            raise SymbolicError(f"parameter {self.name!r} must be a variable such as ?x")
        check_name(self.type_name, "type name")

    def __str__(self) -> str:
        return f"{self.name} - {self.type_name}"


@dataclass(frozen=True)
class Schema:
    """A lifted operator: typed parameters and conditions over them."""

    name: str
    parameters: tuple[Parameter, ...] = ()
    preconditions: tuple[Condition, ...] = ()
    effects: tuple[Literal, ...] = ()
    description: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        check_name(self.name, "schema name")
        params = tuple(self.parameters)
        names = [p.name for p in params]
        if len(set(names)) != len(names):
            raise SymbolicError(f"schema {self.name} repeats a parameter: {', '.join(names)}")
        pre = _conditions(self.preconditions)
        eff = _effects(self.effects)
        unbound = _free_variables(pre, eff) - set(names)
        if unbound:
            raise SymbolicError(
                f"schema {self.name} uses {', '.join(sorted(unbound))} without declaring it as a parameter"
            )
        object.__setattr__(self, "parameters", params)
        object.__setattr__(self, "preconditions", pre)
        object.__setattr__(self, "effects", eff)

    def ground(self, args: Sequence[str] | Mapping[str, str], name: str | None = None) -> Operator:
        """The ground operator for one binding, named `name` or `Schema(arg ...)`-style by default."""
        if isinstance(args, Mapping):
            binding = dict(args)
            missing = [p.name for p in self.parameters if p.name not in binding]
            if missing:
                raise SymbolicError(f"grounding {self.name}: no value for {', '.join(missing)}")
            values = [binding[p.name] for p in self.parameters]
        else:
            values = list(args)
            if len(values) != len(self.parameters):
                raise SymbolicError(
                    f"grounding {self.name}: {len(self.parameters)} parameter(s), got {len(values)} value(s)"
                )
            binding = {p.name: v for p, v in zip(self.parameters, values, strict=True)}
        for v in values:
            check_name(v, "object name")
        return Operator(
            name=name or self.ground_name(values),
            preconditions=tuple(c.substitute(binding) for c in self.preconditions),
            effects=tuple(e.substitute(binding) for e in self.effects),
            description=self.description,
        )

    def ground_name(self, values: Sequence[str]) -> str:
        """`Schema_arg_...`: distinct for distinct bindings, and a valid operator name."""
        return "_".join((self.name, *values)) if values else self.name

    def groundings(self, objects_by_type: Mapping[str, Iterable[str]], *, distinct: bool = False) -> Iterator[Operator]:
        """Every grounding over typed objects; `distinct` skips bindings that repeat an object."""
        pools: list[list[str]] = []
        for p in self.parameters:
            if p.type_name not in objects_by_type:
                raise SymbolicError(
                    f"schema {self.name}: no objects of type {p.type_name!r} "
                    f"(types given: {', '.join(sorted(objects_by_type)) or 'none'})"
                )
            pools.append(sorted(set(objects_by_type[p.type_name])))
        for values in itertools.product(*pools):
            if distinct and len(set(values)) != len(values):
                continue
            yield self.ground(values)
