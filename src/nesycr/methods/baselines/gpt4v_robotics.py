"""GPT4V-Robotics (supplementary B.5, figure 13): a task description from the demonstration, a plan from the views.

The first stage describes the demonstrated domain and goal; the second plans in the
target from that description, its views and the end effector's state, replanning from
scratch rather than adapting the demonstrated steps.
"""

from __future__ import annotations

from nesycr.methods.baselines.common import VLMBaseline, describe_domain, tool_state
from nesycr.methods.baselines.reading import numbered_steps
from nesycr.methods.problem import TransferProblem
from nesycr.methods.specification import TaskSpecification


class GPT4VRobotics(VLMBaseline):
    name = "gpt4v_robotics"

    def specify(self, problem: TransferProblem) -> TaskSpecification:
        domain = describe_domain(self, problem)
        steps = self.ask(
            "gpt4v_plan",
            numbered_steps,
            problem.target_images,
            **self.target_task(problem, domain),
            tool_state=tool_state(problem.target_state),
        )
        return self.specification(problem, steps)
