"""NeSyCR: symbolic world model from the demonstration, counterfactual adaptation to the target."""

from __future__ import annotations

from nesycr.methods.adaptation import AdaptationResult, adapt
from nesycr.methods.problem import TransferProblem, target_state
from nesycr.methods.specification import TaskSpecification
from nesycr.methods.world_model import SymbolicWorldModel, build_world_model
from nesycr.reasoning.protocol import Reasoner
from nesycr.reasoning.registry import make_reasoner
from nesycr.symbolic.atoms import State
from nesycr.symbolic.predicates import DEFAULT_PREDICATES, PredicateSet


class NeSyCR:
    """The method of the paper; `reasoner` defaults to the offline reasoner."""

    name = "nesycr"

    def __init__(
        self,
        reasoner: Reasoner | None = None,
        predicates: PredicateSet = DEFAULT_PREDICATES,
        max_tries: int = 3,
    ) -> None:
        self.reasoner: Reasoner = reasoner if reasoner is not None else make_reasoner("offline")
        self.predicates = predicates
        self.max_tries = max_tries

    def world_model(self, problem: TransferProblem) -> SymbolicWorldModel:
        return build_world_model(
            problem.demo_states,
            problem.demo_objects,
            problem.instruction,
            self.reasoner,
            self.predicates,
            images=problem.demo_images,
            max_tries=self.max_tries,
            refusals=problem.refusals,
        )

    def counterfactual_state(self, problem: TransferProblem) -> State:
        """The target's initial state as the reasoner translates it (the offline one keeps the observer's)."""
        return target_state(problem, self.reasoner, self.predicates)

    def adapt(self, problem: TransferProblem, world_model: SymbolicWorldModel) -> AdaptationResult:
        return adapt(
            world_model,
            self.counterfactual_state(problem),
            problem.target_objects,
            problem.embodiment,
            self.reasoner,
            problem.budget,
            images=problem.target_images,
        )

    def specify(self, problem: TransferProblem) -> TaskSpecification:
        model = self.world_model(problem)
        result = self.adapt(problem, model)
        return TaskSpecification(
            instruction=problem.instruction,
            objects=problem.target_objects,
            embodiment=problem.embodiment,
            procedure=result.procedure,
            goal=model.goal,
            trace=result.trace,
            budget=result.budget,
            budget_used=result.used,
            converged=result.converged,
            method=self.name,
            demonstrated=model.operators,
            demonstrated_keyframes=model.keyframes[1:],
            model_repairs=tuple(str(r) for r in model.repairs),
        )
