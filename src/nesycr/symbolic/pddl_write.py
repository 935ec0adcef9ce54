"""Our domains, problems and ground operators written as PDDL text by the `pddl` library.

Printing goes through the library rather than string templates so that what we write is
what the library (and so `pddl_read`) reads back; the tests also feed it to VAL.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from nesycr.errors import SymbolicError
from nesycr.symbolic.atoms import Atom, Condition, Literal
from nesycr.symbolic.operators import Operator, Parameter
from nesycr.symbolic.pddl_model import ROOT_TYPE, Domain, Problem

_PDDL_NAME = re.compile(r"^[A-Za-z][-_A-Za-z0-9]*$")


def _pddl_name(value: str, what: str) -> str:
    """Our names may hold '.' or start with '_'; PDDL's may not, so refuse rather than mangle."""
    if not _PDDL_NAME.match(value):
        raise SymbolicError(
            f"{what} {value!r} cannot be written as PDDL: a PDDL name is a letter followed by letters, "
            "digits, '-' or '_'; rename it"
        )
    return value


def _type_tags(type_name: str) -> list[str]:
    """The library writes an untyped term for `object`, the root every type is below."""
    return [_pddl_name(type_name, "type")] if type_name != ROOT_TYPE else []


def _lib_term(term: str, types: Mapping[str, str]) -> Any:
    from pddl.logic.terms import Constant, Variable

    tags = _type_tags(types.get(term, ROOT_TYPE))
    if term.startswith("?"):
        return Variable(_pddl_name(term[1:], "variable"), tags)
    return Constant(_pddl_name(term, "object"))


def _lib_atom(atom: Atom, types: Mapping[str, str]) -> Any:
    from pddl.logic.predicates import Predicate as LibPredicate

    name = _pddl_name(atom.predicate, "predicate")
    return LibPredicate(name, *(_lib_term(a, types) for a in atom.args))


def _lib_literal(literal: Literal, types: Mapping[str, str]) -> Any:
    from pddl.logic.base import Not

    atom = _lib_atom(literal.atom, types)
    return atom if literal.positive else Not(atom)


def _lib_condition(condition: Condition, types: Mapping[str, str]) -> Any:
    from pddl.logic.base import And, ForallCondition
    from pddl.logic.terms import Variable

    if isinstance(condition, Literal):
        return _lib_literal(condition, types)
    body = [_lib_literal(lit, {**types, condition.variable: condition.type_name}) for lit in condition.body]
    inner = body[0] if len(body) == 1 else And(*body)
    variable = Variable(_pddl_name(condition.variable[1:], "variable"), _type_tags(condition.type_name))
    return ForallCondition(inner, [variable])


def _lib_and(parts: Sequence[Any]) -> Any:
    from pddl.logic.base import And

    return And(*parts)


def _lib_constant(name: str, type_name: str) -> Any:
    from pddl.logic.terms import Constant

    return Constant(_pddl_name(name, "object"), type_name if type_name != ROOT_TYPE else None)


def _lib_action(name: str, params: Sequence[Parameter], pre: Iterable[Condition], eff: Iterable[Literal]) -> Any:
    from pddl.action import Action

    types = {p.name: p.type_name for p in params}
    variables = [_lib_term(p.name, types) for p in params]
    pre_parts = [_lib_condition(c, types) for c in pre]
    return Action(
        _pddl_name(name, "action name"), variables, _lib_and(pre_parts), _lib_and([_lib_literal(e, types) for e in eff])
    )


def _requirements(values: Iterable[str]) -> list[Any]:
    from pddl.requirements import Requirements

    out = []
    for value in values:
        try:
            out.append(Requirements(value.lstrip(":")))
        except ValueError:
            known = ", ".join(f":{r.value}" for r in Requirements)
            raise SymbolicError(f"unknown PDDL requirement {value!r}: use one of {known}") from None
    return out


def write_domain(domain: Domain) -> str:
    """The domain as PDDL text, printed by the `pddl` library; `read_domain` reads it back equal."""
    from pddl.core import Domain as LibDomain
    from pddl.logic.predicates import Predicate as LibPredicate

    predicates = []
    for name, params in domain.predicate_parameters:
        types = {p.name: p.type_name for p in params}
        predicates.append(LibPredicate(_pddl_name(name, "predicate"), *(_lib_term(p.name, types) for p in params)))
    lib = LibDomain(
        domain.name,
        requirements=_requirements(domain.requirements),
        types={t: (p if p != ROOT_TYPE else None) for t, p in domain.types},
        constants=[_lib_constant(c, t) for c, t in domain.constants],
        predicates=predicates,
        actions=[_lib_action(s.name, s.parameters, s.preconditions, s.effects) for s in domain.schemas],
    )
    return str(lib)


def write_problem(problem: Problem) -> str:
    """The problem as PDDL text, printed by the `pddl` library; `read_problem` reads it back equal."""
    from pddl.core import Problem as LibProblem

    lib = LibProblem(
        problem.name,
        domain_name=problem.domain_name,
        requirements=_requirements(problem.requirements),
        objects=[_lib_constant(o, t) for o, t in problem.objects],
        init=[_lib_atom(a, {}) for a in sorted(problem.init)],
        goal=_lib_and([_lib_condition(c, {}) for c in problem.goal]),
    )
    return str(lib)


def operator_to_pddl_action(operator: Operator) -> str:
    """A ground operator as a PDDL `:action` with no parameters (objects appear as constants).

    PDDL conjunctions are sets, so a literal listed twice is written once.
    """
    return str(_lib_action(operator.name, (), operator.preconditions, operator.effects))
