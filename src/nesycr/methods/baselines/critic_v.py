"""Critic-V (supplementary B.5, figure 14, Table 7): a plan from the demonstration, refined by a VLM critic.

The critic looks at the target (its views and state) and names the most serious problem
of the plan; a corrector applies that feedback as one SEARCH/REPLACE edit of the plan's
lines. The loop ends when the critic finds no issue or the cell's budget (Table 7, the
same numbers as Table 5) is spent; a plan the critic never accepted is marked
unconverged, and the last plan is still the one handed to the code writer.
"""

from __future__ import annotations

import re

from nesycr.errors import AnswerError
from nesycr.methods.adaptation import AdaptationStep
from nesycr.methods.baselines.common import (
    VLMBaseline,
    changing_moments,
    embodiment_text,
    moment_images,
    numbered,
    objects_text,
    sampled_moments,
    state_text,
    states_text,
)
from nesycr.methods.baselines.reading import dashed_items, numbered_steps, patched_plan
from nesycr.methods.problem import TransferProblem
from nesycr.methods.specification import TaskSpecification

NO_ISSUES = re.compile(r"^\W*no\s+(?:major\s+|critical\s+)?issues?\W*$", re.IGNORECASE)


def read_feedback(answer: str) -> str | None:
    """The critic's feedback line, or None when it found no issue."""
    items = dashed_items(answer)
    first = items[0].strip()
    if NO_ISSUES.match(first):
        return None
    if len(first) < 8:
        raise AnswerError(f"the feedback {first!r} says nothing: name the problem and how to fix it, or 'No issues'")
    return first


class CriticV(VLMBaseline):
    name = "critic_v"

    def specify(self, problem: TransferProblem) -> TaskSpecification:
        plan = self.ask(
            "critic_initial_plan",
            numbered_steps,
            moment_images(problem, sampled_moments(problem)),
            instruction=problem.instruction,
            objects=objects_text(problem.demo_objects),
            states=states_text(problem, changing_moments(problem)),
        )
        trace: list[AdaptationStep] = []
        for round_ in range(1, problem.budget + 1):
            feedback = self.ask(
                "critic_feedback",
                read_feedback,
                problem.target_images,
                instruction=problem.instruction,
                objects=objects_text(problem.target_objects),
                embodiment=embodiment_text(problem.embodiment),
                state=state_text(problem.target_state),
                plan=numbered(plan),
            )
            if feedback is None:
                return self.specification(problem, plan, trace=tuple(trace), used=round_ - 1)
            current = plan

            def correct(text: str, current: tuple[str, ...] = current) -> tuple[str, ...]:
                return patched_plan(text, current)

            plan = self.ask(
                "critic_correction",
                correct,
                instruction=problem.instruction,
                objects=objects_text(problem.target_objects),
                plan=numbered(current),
                feedback=feedback,
            )
            trace.append(AdaptationStep(round_, None, None, (), (), None, f"applied after the critique: {feedback}"))
        return self.specification(problem, plan, trace=tuple(trace), used=problem.budget, converged=False)
