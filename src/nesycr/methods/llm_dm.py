"""LLM-DM (supplementary B.4): a planning domain from the demonstration, a classical planner in the target.

The reasoner proposes the domain (the actions a planner may use), the target's initial state
and the demonstration's goal make the problem, and Fast Downward searches it. When it finds
no plan, the reasoner refines the domain with the planner's own words, within the cell's
budget (Table 9: the same numbers as NeSyCR's Table 5). The plan, checked by the symbolic
tool, is the specification the shared code writer turns into a program. Unlike NeSyCR, no
step of the demonstrated procedure is kept as such: the planner replans from scratch.
"""

from __future__ import annotations

import time

from nesycr.errors import ConfigError, PlanningError
from nesycr.methods import fast_downward
from nesycr.methods.adaptation import AdaptationStep
from nesycr.methods.baselines.common import VLMBaseline
from nesycr.methods.baselines.llm_dm_vlm import specify_with_vlm
from nesycr.methods.nesycr import NeSyCR
from nesycr.methods.problem import TransferProblem
from nesycr.methods.specification import TaskSpecification
from nesycr.reasoning.protocol import DomainModeller, DomainRequest, Reasoner, answers_questions
from nesycr.symbolic.execution import Typing, rollout
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.pddl_model import GROUND_REQUIREMENTS, Problem, operator_domain
from nesycr.symbolic.pddl_plan import ground_plan
from nesycr.symbolic.predicates import DEFAULT_PREDICATES, PredicateSet

PLANNER_TIME_S = 60.0
"""Fast Downward's time limit per call (translation and search)."""


class _Questions(VLMBaseline):
    name = "llm_dm"


class LLMDM(NeSyCR):
    """With a VLM the paper's stages write the domain and problem; offline, the world model gives the domain."""

    name = "llm_dm"

    def __init__(
        self,
        reasoner: Reasoner | None = None,
        predicates: PredicateSet = DEFAULT_PREDICATES,
        max_tries: int = 3,
        planner_time_s: float = PLANNER_TIME_S,
    ) -> None:
        super().__init__(reasoner, predicates, max_tries)
        self.planner_time_s = planner_time_s
        fast_downward.planner_script()  # a missing planner fails here, before any episode
        self.questions: _Questions | None = None
        if answers_questions(self.reasoner):
            self.questions = _Questions(self.reasoner, predicates)
            return
        if not isinstance(self.reasoner, DomainModeller):
            raise ConfigError(
                f"llm_dm needs a reasoner that proposes planning domains; {self.reasoner.name!r} does not"
            )
        self.modeller: DomainModeller = self.reasoner

    def specify(self, problem: TransferProblem) -> TaskSpecification:
        if self.questions is not None:
            return specify_with_vlm(self.questions, problem, self.planner_time_s)
        model = self.world_model(problem)
        state = self.counterfactual_state(problem)
        typing = Typing(objects=frozenset(problem.target_objects))
        trace: list[AdaptationStep] = []
        previous: tuple[Operator, ...] = ()
        failure = ""
        planner_seconds = 0.0
        for refinement in range(problem.budget + 1):
            actions = self.modeller.propose_domain(
                DomainRequest(
                    instruction=problem.instruction,
                    objects=problem.target_objects,
                    predicates=self.predicates,
                    embodiment=problem.embodiment,
                    demonstration=model.operators,
                    state=state,
                    goal=model.goal,
                    refinement=refinement,
                    previous=previous,
                    failure=failure,
                    images=problem.target_images,
                )
            )
            domain = operator_domain("demonstrated", actions, problem.target_objects, self.predicates)
            task = Problem("target", domain.name, GROUND_REQUIREMENTS, (), state, model.goal)
            started = time.perf_counter()
            try:
                found = fast_downward.plan(domain, task, time_limit_s=self.planner_time_s)
            except PlanningError as exc:
                failure = str(exc)
                previous = actions
                trace.append(AdaptationStep(refinement + 1, None, None, (), model.goal, None, f"no plan: {failure}"))
                continue
            finally:
                planner_seconds += time.perf_counter() - started
            procedure = ground_plan(domain, task, found)
            check = rollout(state, procedure, model.goal, typing)
            return TaskSpecification(
                instruction=problem.instruction,
                objects=problem.target_objects,
                embodiment=problem.embodiment,
                procedure=procedure,
                goal=model.goal,
                trace=tuple(trace),
                budget=problem.budget,
                budget_used=refinement,
                converged=check.success,
                method=self.name,
                demonstrated=model.operators,
                demonstrated_keyframes=model.keyframes[1:],
                model_repairs=tuple(str(r) for r in model.repairs),
                planner_seconds=planner_seconds,
            )
        raise PlanningError(f"no plan within {problem.budget} domain refinements; the last: {failure}")
