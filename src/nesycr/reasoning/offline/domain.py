"""Planning domains for LLM-DM, offline: the demonstration lifted, then widened on each refinement.

LLM-DM builds a PDDL domain from the demonstration and lets a classical planner search it
in the target; when the planner finds no plan, the domain is refined. The offline reasoner
does the same without a model, in three steps of what it knows:

0. the demonstrated operators, lifted by role (`lifting.lift_all`) and ground over the
   target's objects: the demonstration's own actions, on whatever they now apply to;
1. plus the same schemas over the target end effector's predicates (a tool swap);
2. plus the general tabletop library for that end effector (`library.library`).

After that it has nothing left to add, and says so.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence

from nesycr.errors import ReasonerError
from nesycr.reasoning.offline.families import family_of, state_family
from nesycr.reasoning.offline.library import library, translate_schema
from nesycr.reasoning.offline.lifting import lift_all
from nesycr.reasoning.offline.roles import infer_roles, operator_changes
from nesycr.reasoning.offline.search import distinct, ground, ground_library, typed_pools
from nesycr.reasoning.protocol import DomainRequest
from nesycr.symbolic.operators import Operator

REFINEMENTS = 2
"""Refinements the offline reasoner can make: the tool's counterparts, then the library."""


def propose_domain(request: DomainRequest) -> tuple[Operator, ...]:
    if request.refinement > REFINEMENTS:
        raise ReasonerError(
            f"the offline reasoner has no action left to add after {REFINEMENTS} refinements "
            f"(the planner said: {request.failure}); use the 'llm' reasoner to refine the domain further"
        )
    facts: list[Iterable[object]] = [request.state, request.goal]
    facts.extend(op.preconditions + op.effects for op in request.demonstration)
    roles = infer_roles(request.objects, facts, operator_changes(request.demonstration))
    pools = typed_pools(roles, request.objects)
    family = state_family(request.state) or family_of(request.embodiment)
    schemas = lift_all(request.demonstration, roles)
    actions = [op for schema in schemas for op in ground(schema, pools)]
    if request.refinement >= 1:
        actions += [op for schema in schemas for op in ground(translate_schema(schema, family), pools)]
    if request.refinement >= 2:
        actions += ground_library(library(family), roles, pools)
    return named_apart(actions)


def named_apart(actions: Sequence[Operator]) -> tuple[Operator, ...]:
    """Distinct actions only (same preconditions and effects: one), with names unique regardless of case."""
    kept = distinct(actions)
    uses: Counter[str] = Counter()
    out = []
    for op in kept:
        uses[op.name.lower()] += 1
        n = uses[op.name.lower()]
        out.append(op if n == 1 else Operator(f"{op.name}_{n}", op.preconditions, op.effects, op.description))
    return tuple(out)
