"""Statler (supplementary B.5, figure 16, Table 8): plan a few actions at a time against a world state kept in memory.

A task description comes from the demonstration; the target's initial state is translated
from its views over NeSyCR's predicates (the same `translate_observation` stage, so the
privileged observer applies exactly as for NeSyCR); then each round asks for at most ten
next actions and the state after them, which becomes the memory of the next round. It
stops when the model says the goal is reached or the cell's budget (Table 8) is spent.
"""

from __future__ import annotations

import re

from nesycr.errors import AnswerError
from nesycr.methods.adaptation import AdaptationStep
from nesycr.methods.baselines.common import (
    VLMBaseline,
    describe_domain,
    numbered,
    state_text,
)
from nesycr.methods.baselines.reading import dashed_items, goal_reached, numbered_steps
from nesycr.methods.problem import TransferProblem, target_state
from nesycr.methods.specification import TaskSpecification
from nesycr.reasoning.llm.vocabulary import Vocabulary
from nesycr.symbolic.atoms import State

STEPS_PER_ROUND = 10
PREDICTED_STATE = "Predicted State"


def read_round(answer: str, vocabulary: Vocabulary) -> tuple[tuple[str, ...], State] | None:
    """The next actions and the predicted state, or None when the goal is reached."""
    if goal_reached(answer):
        return None
    steps = numbered_steps(answer, stop_at=PREDICTED_STATE)
    if len(steps) > STEPS_PER_ROUND:
        raise AnswerError(f"{len(steps)} actions in one round: give at most {STEPS_PER_ROUND}, then the state")
    parts = re.split(rf"^[\s#*]*{PREDICTED_STATE}", answer, maxsplit=1, flags=re.IGNORECASE | re.MULTILINE)
    if len(parts) < 2:
        raise AnswerError(f"the answer has no '{PREDICTED_STATE}:' section after the actions; add it")
    tail = parts[1]
    atoms = set()
    for number, item in enumerate(dashed_items(tail), start=1):
        literal = vocabulary.literal(item.strip().rstrip("."), f"predicted state, atom {number}")
        if not literal.positive:
            raise AnswerError(f"predicted state, atom {number}: list only the atoms that hold, not {item!r}")
        atoms.add(literal.atom)
    return steps, frozenset(atoms)


class Statler(VLMBaseline):
    name = "statler"

    def specify(self, problem: TransferProblem) -> TaskSpecification:
        domain = describe_domain(self, problem)
        state = target_state(problem, self.reasoner, self.predicates)
        vocabulary = Vocabulary.of(self.predicates, problem.target_objects)
        plan: list[str] = []
        trace: list[AdaptationStep] = []
        for round_ in range(1, problem.budget + 1):
            answer = self.ask(
                "statler_plan",
                lambda text: read_round(text, vocabulary),
                problem.target_images,
                **self.target_task(problem, domain),
                previous=numbered(plan),
                state=state_text(state),
            )
            if answer is None:
                if not plan:
                    raise AnswerError("statler: the goal was declared reached before any action was planned")
                return self.specification(problem, plan, trace=tuple(trace), used=round_ - 1)
            steps, state = answer
            plan.extend(steps)
            trace.append(AdaptationStep(round_, None, None, (), (), None, f"applied: {len(steps)} more actions"))
        if not plan:
            raise AnswerError("statler: no action was planned within the budget")
        return self.specification(problem, plan, trace=tuple(trace), used=problem.budget, converged=False)
