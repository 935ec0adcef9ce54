"""Plans in the planners' text form, and their grounding against a domain and problem.

Plans are read by hand, not through the `pddl` library: a plan file is one
`(action arg ...)` a line, and planners add `;` comments (cost lines) that are not PDDL.
"""

from __future__ import annotations

from collections.abc import Iterable

from nesycr.errors import ParseError, SymbolicError
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.pddl_model import Domain, PlanStep, Problem


def parse_plan(text: str, source: str = "<plan>") -> tuple[PlanStep, ...]:
    """Plan lines `(action arg ...)`; blank lines and `;` comments are skipped."""
    steps: list[PlanStep] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        body = raw.split(";", 1)[0].strip()
        if not body:
            continue
        column = raw.index(body[0]) + 1
        words = body[1:-1].split() if body.startswith("(") and body.endswith(")") else None
        if not words or any(c in body[1:-1] for c in "()"):
            raise ParseError(
                "a plan step is one '(action arg ...)' per line",
                text=raw,
                line=number,
                column=column,
                source=source,
            )
        try:
            steps.append(PlanStep(words[0], tuple(words[1:])))
        except SymbolicError as exc:
            raise ParseError(str(exc), text=raw, line=number, column=column, source=source) from exc
    return tuple(steps)


def ground_plan(domain: Domain, problem: Problem, plan: Iterable[PlanStep]) -> tuple[Operator, ...]:
    """Ground each step's schema, checking arity, objects and parameter types.

    Objects are matched case-insensitively, as PDDL names are, and the operator uses the
    spelling the problem declares, so its atoms meet the problem's state.
    """
    types = {o.lower(): (o, t) for o, t in problem.object_types(domain).items()}
    out: list[Operator] = []
    for index, step in enumerate(plan):
        schema = domain.schema(step.name)
        if len(step.args) != len(schema.parameters):
            raise SymbolicError(
                f"plan step {index} {step}: {schema.name} takes {len(schema.parameters)} argument(s), "
                f"got {len(step.args)}"
            )
        values = []
        for arg, param in zip(step.args, schema.parameters, strict=True):
            if arg.lower() not in types:
                raise SymbolicError(
                    f"plan step {index} {step}: unknown object {arg!r}; "
                    "declare it in the problem's :objects or the domain's :constants"
                )
            name, type_name = types[arg.lower()]
            if not domain.is_subtype(type_name, param.type_name):
                raise SymbolicError(
                    f"plan step {index} {step}: {name} is a {type_name}, {param.name} needs a {param.type_name}"
                )
            values.append(name)
        out.append(schema.ground(values))
    return tuple(out)
