"""What every VLM baseline shares: the questioner, the scene's text forms, and the specification it ends with."""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from typing import TypeVar

from nesycr.embodiment import Embodiment
from nesycr.errors import ConfigError
from nesycr.methods.adaptation import AdaptationStep
from nesycr.methods.baselines.reading import single_fenced_line
from nesycr.methods.problem import TransferProblem
from nesycr.methods.specification import TaskSpecification
from nesycr.reasoning.protocol import Image, Question, Questioner, Reasoner, answers_questions
from nesycr.symbolic.atoms import State
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.predicates import DEFAULT_PREDICATES, PredicateSet
from nesycr.symbolic.text import format_state

T = TypeVar("T")
DEMONSTRATION_MOMENTS = 6
"""How many demonstration moments a whole-demonstration question shows as images (first and last included)."""
SKIPPED_WORDS = frozenset({"the", "a", "an", "of", "to", "and", "with", "its", "it", "then"})
TOOL_PREDICATES = ("FingerGripper", "VacuumSuction", "Gripper", "Vacuum")


class VLMBaseline:
    """A baseline that asks a VLM free-form questions; refused at once without one."""

    name = "vlm_baseline"

    def __init__(self, reasoner: Reasoner | None = None, predicates: PredicateSet = DEFAULT_PREDICATES) -> None:
        if reasoner is None or not answers_questions(reasoner):
            who = reasoner.name if reasoner is not None else "offline"
            raise ConfigError(
                f"{self.name} asks a vision-language model free-form questions, which the "
                f"{who!r} reasoner cannot answer; run it with --reasoner llm (and --model, "
                "--base-url or OPENAI_API_KEY), or choose nesycr, no_adaptation or llm_dm to run offline"
            )
        assert isinstance(reasoner, Questioner)
        self.reasoner: Reasoner = reasoner
        self.questioner: Questioner = reasoner
        self.predicates = predicates

    def ask(self, prompt: str, read: Callable[[str], T], images: Sequence[Image] = (), **values: str) -> T:
        return self.questioner.ask(Question(prompt, tuple(sorted(values.items())), tuple(images)), read)

    def target_task(self, problem: TransferProblem, domain: str) -> dict[str, str]:
        """What a planning stage is told of the task and the target: predicates, description, objects, tool."""
        return {
            "predicates": self.predicates.glossary(),
            "domain": domain,
            "instruction": problem.instruction,
            "objects": objects_text(problem.target_objects),
            "embodiment": embodiment_text(problem.embodiment),
        }

    def specification(
        self,
        problem: TransferProblem,
        steps: Sequence[str],
        *,
        trace: tuple[AdaptationStep, ...] = (),
        used: int = 0,
        converged: bool = True,
    ) -> TaskSpecification:
        """The plan in words as the procedure the shared code writer turns into a program."""
        return TaskSpecification(
            instruction=problem.instruction,
            objects=problem.target_objects,
            embodiment=problem.embodiment,
            procedure=step_operators(steps),
            trace=trace,
            budget=problem.budget,
            budget_used=used,
            converged=converged,
            method=self.name,
        )


def step_operators(steps: Sequence[str]) -> tuple[Operator, ...]:
    """Each plan step as an operator named after its words, its text kept as the description.

    A baseline's plan has no preconditions or effects: it is what the model wrote, and the
    code writer reads it as such.
    """
    return tuple(Operator(step_name(step, i), description=step) for i, step in enumerate(steps, start=1))


def step_name(step: str, number: int) -> str:
    words = [w for w in re.findall(r"[A-Za-z][A-Za-z0-9]*", step) if w.lower() not in SKIPPED_WORDS]
    name = "".join(w[0].upper() + w[1:] for w in words[:6])
    return name or f"Step{number}"


def state_text(state: State) -> str:
    return format_state(state) or "None"


def objects_text(objects: Sequence[str]) -> str:
    return ", ".join(objects) or "None"


def numbered(lines: Sequence[str]) -> str:
    return "\n".join(f"{i}. {line}" for i, line in enumerate(lines, start=1)) or "None"


def embodiment_text(embodiment: Embodiment) -> str:
    if embodiment is Embodiment.GRIPPER:
        return "a two-finger gripper (FingerGripper)"
    return "a vacuum suction cup (VacuumSuction)"


def tool_state(state: State) -> str:
    """The end effector's atoms of a state (GPT4V-Robotics is told the gripper's state, not the scene's)."""
    return state_text(frozenset(a for a in state if a.predicate.startswith(TOOL_PREDICATES)))


def changing_moments(problem: TransferProblem) -> tuple[int, ...]:
    """The demonstration keyframes whose state differs from the one before (the first always counts)."""
    states = problem.demo_states
    return tuple(i for i in range(len(states)) if i == 0 or states[i] != states[i - 1])


def sampled_moments(problem: TransferProblem, count: int = DEMONSTRATION_MOMENTS) -> tuple[int, ...]:
    """`count` changing keyframes spread evenly over the demonstration, first and last included."""
    moments = changing_moments(problem)
    if len(moments) <= count:
        return moments
    picks = {moments[round(i * (len(moments) - 1) / (count - 1))] for i in range(count)}
    return tuple(sorted(picks))


def moment_images(problem: TransferProblem, moments: Sequence[int]) -> tuple[Image, ...]:
    if not problem.demo_images:
        return ()
    return tuple(image for i in moments for image in problem.demo_images[i])


def states_text(problem: TransferProblem, moments: Sequence[int]) -> str:
    """The state at each of `moments`, under a heading with its timestep number."""
    return "\n\n".join(f"Timestep {n}:\n{state_text(problem.demo_states[i])}" for n, i in enumerate(moments, 1))


def describe_domain(method: VLMBaseline, problem: TransferProblem) -> str:
    """The demonstrated task's domain and goal in one line (GPT4V-Robotics' first stage, shared by three more)."""
    moments = sampled_moments(problem)
    return method.ask(
        "describe_domain",
        lambda text: single_fenced_line(text, "domain description"),
        moment_images(problem, moments),
        instruction=problem.instruction,
        objects=objects_text(problem.demo_objects),
        states=states_text(problem, changing_moments(problem)),
    )
