"""The symbolic tool: atoms, states, operators, forward execution, and text/PDDL in and out.

Importing it does not import the `pddl` library; only reading or writing PDDL does.
"""

from nesycr.symbolic.atoms import (
    Atom,
    Condition,
    Forall,
    Literal,
    State,
    condition_literals,
    is_variable,
    objects_of,
    state_of,
)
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
from nesycr.symbolic.pddl_model import Domain, PlanStep, Problem
from nesycr.symbolic.pddl_plan import ground_plan, parse_plan
from nesycr.symbolic.pddl_read import read_domain, read_problem
from nesycr.symbolic.pddl_write import operator_to_pddl_action, write_domain, write_problem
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
    "Domain",
    "Forall",
    "Literal",
    "Operator",
    "Parameter",
    "PlanStep",
    "Predicate",
    "PredicateSet",
    "Problem",
    "Rollout",
    "Schema",
    "State",
    "Typing",
    "Verification",
    "apply_effects",
    "condition_literals",
    "execute",
    "format_condition",
    "format_operator",
    "format_operators",
    "format_state",
    "ground_plan",
    "is_variable",
    "objects_of",
    "operator_to_pddl_action",
    "parse_atom",
    "parse_condition",
    "parse_literal",
    "parse_operators",
    "parse_plan",
    "parse_state",
    "read_domain",
    "read_problem",
    "rollout",
    "state_difference",
    "state_of",
    "unmet_preconditions",
    "verify",
    "violations",
    "write_domain",
    "write_problem",
]
