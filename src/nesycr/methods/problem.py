"""What every method is given, and the one call every method answers.

A `TransferProblem` is one demonstration (its symbolic states, objects, instruction and
optionally its views) and one target (its observed state, objects, end effector and
optionally its views). Baselines are other ways from the same problem to a
`TaskSpecification`; code synthesis and execution are shared.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from nesycr.embodiment import Embodiment
from nesycr.methods.specification import TaskSpecification
from nesycr.methods.world_model import Refusal
from nesycr.reasoning.protocol import Image, ObservationRequest, Reasoner
from nesycr.symbolic.atoms import State
from nesycr.symbolic.predicates import PredicateSet


@dataclass(frozen=True)
class TransferProblem:
    instruction: str
    demo_states: tuple[State, ...]
    demo_objects: tuple[str, ...]
    target_state: State
    """The target's observer state at reset; a VLM reasoner may re-derive it from `target_images`."""
    target_objects: tuple[str, ...]
    embodiment: Embodiment
    """The target's end effector."""
    budget: int
    """Exploration budget: the episode's own (Table 5, `nesycr.vocabulary.Cell.exploration_budget`)."""
    demo_images: Sequence[Sequence[Image]] = ()
    """Per demonstration keyframe, its views."""
    target_images: tuple[Image, ...] = ()
    refusals: tuple[Refusal, ...] = ()
    """Operators the code writer refused on an earlier try at this problem, for the world model to mend."""


def target_state(problem: TransferProblem, reasoner: Reasoner, predicates: PredicateSet) -> State:
    """The target's initial state as the reasoner translates it from the views (the privileged observer's
    state goes with the request; the offline reasoner, and a VLM told to `use` it, keep it)."""
    return reasoner.translate_observation(
        ObservationRequest(
            purpose="counterfactual initial state",
            instruction=problem.instruction,
            objects=problem.target_objects,
            predicates=predicates,
            images=problem.target_images,
            reference_state=problem.target_state,
        )
    )


@runtime_checkable
class Method(Protocol):
    name: str

    def specify(self, problem: TransferProblem) -> TaskSpecification: ...
