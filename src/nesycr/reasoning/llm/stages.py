"""Each stage's prompt values, built from the protocol's request and nothing else.

One function per stage turns a frozen request into the strings its prompt file's
placeholders name. Adding a stage: a prompt file in `reasoning/prompts/`, a builder here,
an answer model in `schemas.py`, a parser in `parsing.py`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from nesycr.embodiment import Embodiment
from nesycr.reasoning.llm.prompts import PromptTemplate
from nesycr.reasoning.protocol import (
    CodeRequest,
    GoalRequest,
    Image,
    ObservationRequest,
    PatchRequest,
    TransitionRequest,
)
from nesycr.symbolic.atoms import Atom, Literal, State
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.text import format_operator, format_operators, format_state

NONE = "None"
TARGET_PURPOSES = ("target", "counterfactual", "deployment")


def _objects(objects: Iterable[str]) -> str:
    return ", ".join(objects) or NONE


def _state(state: Iterable[Atom]) -> str:
    return format_state(state) or NONE


def _literals(literals: Sequence[Literal]) -> str:
    return "\n".join(f"- {lit}" for lit in literals) or NONE


def _blocks(operators: Sequence[Operator]) -> str:
    return format_operators(operators) or NONE


def _feedback(forms: PromptTemplate, feedback: str) -> str:
    return "\n" + forms.render("feedback", {"feedback": feedback.strip()}) + "\n" if feedback.strip() else ""


def embodiment_text(embodiment: Embodiment) -> str:
    if embodiment is Embodiment.GRIPPER:
        return "a two-finger gripper, (FingerGripper); its predicates are the Gripper... ones"
    return "a vacuum suction cup, (VacuumSuction); its predicates are the Vacuum... ones"


def difference(before: State, after: State) -> str:
    added = [f"(+) {a}" for a in sorted(after - before)]
    removed = [f"(-) {a}" for a in sorted(before - after)]
    return "\n".join(added + removed) or "(no atom changed)"


def _one_line(before: State, after: State) -> str:
    changes = [f"(+) {a}" for a in sorted(after - before)] + [f"(-) {a}" for a in sorted(before - after)]
    return "; ".join(changes) or "(no atom changed)"


def demonstration_changes(states: Sequence[State], index: int = 0, window: int = 0, until: int = 0) -> str:
    """What the steps around steps `index` to `until` changed, one line a step, so a step is seen in its task.

    `window` steps on each side, or every step when it is 0: the whole list in every request
    would make labelling a demonstration cost the square of its length.
    """
    if len(states) < 2:
        return ""
    steps = len(states) - 1
    until = max(index, until)
    first, last = (1, steps) if window == 0 or index == 0 else (max(1, index - window), min(steps, until + window))
    lines = [f"Step {i}: {_one_line(states[i - 1], states[i])}" for i in range(first, last + 1)]
    if (first, last) == (1, steps):
        heading = "What each step of the whole demonstration changed, for context:"
    else:
        heading = f"What steps {first} to {last} of the demonstration's {steps} changed, for context:"
    return f"\n{heading}\n" + "\n".join(lines) + "\n"


def transition_values(
    request: TransitionRequest, forms: PromptTemplate, context: bool = True, window: int = 0
) -> dict[str, str]:
    return {
        "predicates": request.predicates.glossary(),
        "instruction": request.instruction.strip(),
        "objects": _objects(request.objects),
        "index": str(request.index),
        "before": _state(request.before),
        "after": _state(request.after),
        "difference": difference(request.before, request.after),
        "demonstration": demonstration_changes(request.demonstration, request.index, window) if context else "",
        "feedback": _feedback(forms, request.feedback),
    }


def label_steps(request: TransitionRequest, batch: int) -> tuple[int, ...]:
    """The steps one label request asks about: `batch` from the request's own, where the request
    carries the demonstration it is a step of, has no verdict to answer and nothing refused."""
    demo = request.demonstration
    steps = len(demo) - 1
    alone = (request.index,)
    if batch < 2 or request.feedback.strip() or request.refused or not 1 <= request.index <= steps:
        return alone
    if (demo[request.index - 1], demo[request.index]) != (request.before, request.after):
        return alone
    return tuple(range(request.index, min(steps, request.index + batch - 1) + 1))


def _state_caption(state: int, first: int, last: int) -> str:
    if state == first - 1:
        return f"before step {first}"
    if state == last:
        return f"after step {last}"
    return f"after step {state}, before step {state + 1}"


def batch_images(request: TransitionRequest, steps: Sequence[int]) -> tuple[Image, ...]:
    """The views of the states around the asked steps, each captioned with the steps it lies between."""
    first, last = steps[0], steps[-1]
    if len(request.views) < len(request.demonstration):
        return ()
    return tuple(
        Image(f"{_state_caption(state, first, last)} ({image.caption} of the recording)", image.png)
        for state in range(first - 1, last + 1)
        for image in request.views[state]
    )


def transitions_values(
    request: TransitionRequest, steps: Sequence[int], forms: PromptTemplate, context: bool = True, window: int = 0
) -> dict[str, str]:
    demo = request.demonstration
    first, last = steps[0], steps[-1]
    asked = "\n".join(
        f"\nStep {step}, state before it:\n{_state(demo[step - 1])}\n\nWhat step {step} changed:\n"
        + difference(demo[step - 1], demo[step])
        for step in steps
    )
    return {
        "predicates": request.predicates.glossary(),
        "instruction": request.instruction.strip(),
        "objects": _objects(request.objects),
        "first": str(first),
        "last": str(last),
        "asked": asked,
        "after": _state(demo[last]),
        "demonstration": demonstration_changes(demo, first, window, last) if context else "",
        "feedback": _feedback(forms, request.feedback),
    }


def is_target(request: ObservationRequest) -> bool:
    """Whether the request asks for the counterfactual initial state of the deployment scene."""
    purpose = request.purpose.lower()
    return any(word in purpose for word in TARGET_PURPOSES)


def observation_values(request: ObservationRequest, forms: PromptTemplate, show_reference: bool) -> dict[str, str]:
    observed = ""
    if show_reference and request.reference_state is not None:
        observed = (
            "\nAtoms reported by the scene's state observer (check them against the images, and complete "
            "them):\n" + _state(request.reference_state) + "\n"
        )
    context = f"\nContext: {request.context.strip()}\n" if request.context.strip() else ""
    return {
        "predicates": request.predicates.glossary(),
        "instruction": request.instruction.strip(),
        "objects": _objects(request.objects),
        "context": context,
        "observed": observed,
        "feedback": _feedback(forms, request.feedback),
    }


def goal_values(request: GoalRequest) -> dict[str, str]:
    final = request.states[-1] if request.states else frozenset()
    return {
        "predicates": request.predicates.glossary(),
        "instruction": request.instruction.strip(),
        "objects": _objects(request.objects),
        "operators": _blocks(request.operators),
        "final_state": _state(final),
        "default_goal": _literals(request.default_goal),
    }


def _names(blocks: str) -> str:
    """The action names of a patch side: the first line of each block."""
    names = [block.strip().splitlines()[0].strip() for block in blocks.split("\n\n") if block.strip()]
    if len(names) > 4:
        return f"{len(names)} actions ({names[0]} ... {names[-1]})"
    return ", ".join(names) or "nothing"


def _history(request: PatchRequest) -> str:
    """Earlier proposals, each in one line by the actions it replaced and put in, with what became of it.

    An applied proposal is in the plan above already, so its blocks would only repeat it. The
    latest proposal, if it was not applied, is shown in full: it is the one to correct.
    """
    if not request.history:
        return ""
    lines = ["", "Earlier proposals for this plan and what became of them:"]
    last = len(request.history)
    for number, attempt in enumerate(request.history, start=1):
        patch = attempt.patch
        if patch is None:
            lines.append(f"{number}. (no usable patch) -> {attempt.verdict}")
        elif number == last and not attempt.applied:
            lines.append(f"{number}. SEARCH:\n{patch.search or NONE}\nREPLACE:\n{patch.replace or NONE}")
            lines.append(f"   -> {attempt.verdict}")
        else:
            lines.append(f"{number}. replaced {_names(patch.search)} with {_names(patch.replace)} -> {attempt.verdict}")
    return "\n".join(lines) + "\n"


UNCHANGED_STATE = "The state before the first action, above: no action has run yet."
"""Stands for the failing state when nothing ran, so the patch request does not print the same state twice."""
KINDS_LABEL = "Kinds of action in the demonstration (a name alone: the plan above holds that action as it is):"


def _kinds(operators: Sequence[Operator], plan: Sequence[Operator]) -> str:
    """Each demonstrated kind once, in demonstration order; by name only where the plan shows its block.

    Only a name whose every block in the plan is this very block is shortened, so the name
    alone says which block it is; the first patch of a plan otherwise repeats the whole plan.
    """
    seen: dict[str, Operator] = {}
    for op in operators:
        seen.setdefault(op.name, op)
    in_plan: dict[str, set[Operator]] = {}
    for op in plan:
        in_plan.setdefault(op.name, set()).add(op)
    parts: list[str] = []
    for op in seen.values():
        if in_plan.get(op.name) != {op}:
            parts.append(format_operator(op))
        elif parts and "- Preconditions:" not in parts[-1]:
            parts[-1] += "\n" + op.name  # consecutive names alone share a paragraph, one a line
        else:
            parts.append(op.name)
    return "\n\n".join(parts) or NONE


def patch_procedure(request: PatchRequest) -> tuple[Operator, ...]:
    failing = (request.failing,) if request.failing is not None else ()
    return (*request.executed, *failing, *request.remaining)


def _nothing_ran(request: PatchRequest) -> bool:
    return not request.executed and bool(request.states) and request.states[0] == request.state


def patch_values(request: PatchRequest) -> dict[str, str]:
    failing = (
        format_operator(request.failing)
        if request.failing is not None
        else "None: every action can be executed, but the plan ends before the goal holds; "
        "extend it (SEARCH the last action and REPLACE it with itself followed by the missing actions)"
    )
    return {
        "predicates": request.predicates.glossary(),
        "instruction": request.instruction.strip(),
        "objects": _objects(request.objects),
        "embodiment": embodiment_text(request.embodiment),
        "initial_state": _state(request.states[0]) if request.states else "(not given)",
        "executed": _blocks(request.executed),
        "failing": failing,
        "remaining": _blocks(request.remaining),
        "state": UNCHANGED_STATE if _nothing_ran(request) else _state(request.state),
        "violated": _literals(request.violated),
        "goal": _literals(request.goal),
        "unmet_goal": _literals(request.unmet_goal),
        "demonstration": _kinds(request.demonstration, patch_procedure(request)),
        "history": _history(request),
    }


def code_values(request: CodeRequest, forms: PromptTemplate) -> dict[str, str]:
    steps = [
        f"{i}. {op.name}" + (f": {op.description}" if op.description else "")
        for i, op in enumerate(request.procedure, start=1)
    ]
    procedure = "\n".join(steps) or NONE
    if any(op.preconditions or op.effects for op in request.procedure):
        procedure += "\n\nEach action with its preconditions and effects:\n" + _blocks(request.procedure)
    return {
        "api_reference": request.api_reference.strip(),
        "instruction": request.instruction.strip(),
        "objects": _objects(request.objects),
        "embodiment": embodiment_text(request.embodiment),
        "procedure": procedure,
        "scene": "\nHow the lids and drawers of this scene move (the API does not say):\n"
        + request.scene.strip()
        + "\n"
        if request.scene.strip()
        else "",
        "feedback": _feedback(forms, request.feedback),
    }
