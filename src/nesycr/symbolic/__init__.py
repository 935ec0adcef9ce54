"""The symbolic tool: atoms, states, operators, forward execution, and text/PDDL in and out."""

from nesycr.symbolic.atoms import Atom, Condition, Forall, Literal, State, is_variable, objects_of, state_of
from nesycr.symbolic.execution import (
    Rollout,
    Typing,
    Verification,
    apply_effects,
    execute,
    rollout,
    state_difference,
    unmet_preconditions,
    verify,
    violations,
)
from nesycr.symbolic.operators import Operator, Parameter, Schema
from nesycr.symbolic.predicates import DEFAULT_PREDICATES, Predicate, PredicateSet
from nesycr.symbolic.text import (
    format_condition,
    format_operator,
    format_operators,
    format_state,
    parse_atom,
    parse_condition,
    parse_literal,
    parse_operators,
    parse_state,
)

__all__ = [
    "DEFAULT_PREDICATES",
    "Atom",
    "Condition",
    "Forall",
    "Literal",
    "Operator",
    "Parameter",
    "Predicate",
    "PredicateSet",
    "Rollout",
    "Schema",
    "State",
    "Typing",
    "Verification",
    "apply_effects",
    "execute",
    "format_condition",
    "format_operator",
    "format_operators",
    "format_state",
    "is_variable",
    "objects_of",
    "parse_atom",
    "parse_condition",
    "parse_literal",
    "parse_operators",
    "parse_state",
    "rollout",
    "state_difference",
    "state_of",
    "unmet_preconditions",
    "verify",
    "violations",
]
