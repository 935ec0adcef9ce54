"""Demo2Code (supplementary B.5, figure 12): summarise the demonstration, then predict actions for the target.

Observation prediction describes each moment of the demonstration at which the state
changed, from its three views and state; action prediction reads those descriptions with
the target's objects, state and end effector, the only place the deployment enters, and
names the actions. No step checks them: Demo2Code has no explicit adaptation.
"""

from __future__ import annotations

from nesycr.methods.baselines.common import (
    VLMBaseline,
    changing_moments,
    embodiment_text,
    objects_text,
    state_text,
)
from nesycr.methods.baselines.reading import dashed_items, numbered_steps
from nesycr.methods.problem import TransferProblem
from nesycr.methods.specification import TaskSpecification


class Demo2Code(VLMBaseline):
    name = "demo2code"

    def specify(self, problem: TransferProblem) -> TaskSpecification:
        moments = changing_moments(problem)
        observations = []
        for number, index in enumerate(moments, start=1):
            images = problem.demo_images[index] if problem.demo_images else ()
            line = self.ask(
                "demo2code_observation",
                lambda text: dashed_items(text)[0],
                images,
                instruction=problem.instruction,
                objects=objects_text(problem.demo_objects),
                timestep=str(number),
                timesteps=str(len(moments)),
                state=state_text(problem.demo_states[index]),
            )
            observations.append(f"Timestep {number}: {line}")
        steps = self.ask(
            "demo2code_actions",
            numbered_steps,
            problem.target_images,
            predicates=self.predicates.glossary(),
            instruction=problem.instruction,
            objects=objects_text(problem.target_objects),
            embodiment=embodiment_text(problem.embodiment),
            state=state_text(problem.target_state),
            observations="\n".join(observations),
        )
        return self.specification(problem, steps)
