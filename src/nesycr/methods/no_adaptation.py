"""The no-adaptation control: the demonstrated procedure, passed to the target unchanged.

It builds the same symbolic world model as NeSyCR and skips adaptation, so a report can
show what adaptation buys. `converged` says whether the unchanged procedure happens to be
consistent in the target and reach the goal there (symbolically).
"""

from __future__ import annotations

from nesycr.methods.nesycr import NeSyCR
from nesycr.methods.problem import TransferProblem
from nesycr.methods.specification import TaskSpecification
from nesycr.symbolic.execution import Typing, rollout


class NoAdaptation(NeSyCR):
    name = "no_adaptation"

    def specify(self, problem: TransferProblem) -> TaskSpecification:
        model = self.world_model(problem)
        state = self.counterfactual_state(problem)
        check = rollout(state, model.operators, model.goal, Typing(objects=frozenset(problem.target_objects)))
        return TaskSpecification(
            instruction=problem.instruction,
            objects=problem.target_objects,
            embodiment=problem.embodiment,
            procedure=model.operators,
            goal=model.goal,
            budget=0,
            budget_used=0,
            converged=check.success,
            method=self.name,
            demonstrated=model.operators,
            demonstrated_keyframes=model.keyframes[1:],
            model_repairs=tuple(str(r) for r in model.repairs),
        )
