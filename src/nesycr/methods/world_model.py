"""Symbolic world model construction from one demonstration (the paper's B.4.1).

The states s0..sT come from the state observer. A keyframe whose state equals the one
before it (a motion that changed no atom) is merged into the next transition: it is
dropped before labelling, because an operator's effects may never be empty, and
`keyframes` records which recorded keyframe each kept state is. For every remaining
transition the reasoner names one operator; the symbolic tool checks that its
preconditions hold in s(t-1) and that its effects turn s(t-1) into s(t) on every atom
they touch. A failed check goes back to the reasoner with the mismatch, up to
`max_tries` answers per transition; then construction fails with `ReasonerError`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from nesycr.errors import UNRECOVERABLE, ReasonerError, SymbolicError
from nesycr.methods.goal import default_goal
from nesycr.reasoning.protocol import GoalRequest, Image, Reasoner, TransitionRequest
from nesycr.symbolic.atoms import Literal, State
from nesycr.symbolic.execution import Typing, apply_effects, unmet_preconditions
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.predicates import DEFAULT_PREDICATES, PredicateSet


@dataclass(frozen=True)
class LabelAttempt:
    """One answer for one transition and what the symbolic check said about it."""

    transition: int
    attempt: int
    operator: Operator | None
    verdict: str
    """"verified", or why the answer was refused."""

    @property
    def accepted(self) -> bool:
        return self.verdict == "verified"


@dataclass(frozen=True)
class SymbolicWorldModel:
    """States s0..sT, one verified operator per transition, and the goal."""

    instruction: str
    objects: tuple[str, ...]
    states: tuple[State, ...]
    keyframes: tuple[int, ...]
    """For each kept state, the index of the recorded keyframe it came from."""
    operators: tuple[Operator, ...]
    goal: tuple[Literal, ...]
    default_goal: tuple[Literal, ...]
    trace: tuple[LabelAttempt, ...]
    predicates: PredicateSet = DEFAULT_PREDICATES

    @property
    def reasks(self) -> int:
        """Answers refused by the symbolic check (each led to a re-ask)."""
        return sum(not a.accepted for a in self.trace)


def merge_unchanged(states: Sequence[State]) -> tuple[tuple[State, ...], tuple[int, ...]]:
    """Drop each state equal to the one kept before it; return the kept states and their indices."""
    kept: list[State] = []
    index: list[int] = []
    for i, state in enumerate(states):
        if kept and state == kept[-1]:
            continue
        kept.append(frozenset(state))
        index.append(i)
    return tuple(kept), tuple(index)


def check_transition(before: State, after: State, op: Operator, predicates: PredicateSet, typing: Typing) -> str | None:
    """None when `op` verifies for before -> after, else what is wrong, for the reasoner to read."""
    try:
        predicates.check_all([*op.preconditions, *op.effects])
        unmet = unmet_preconditions(before, op, typing)
    except SymbolicError as exc:
        return f"{op.name} is not well formed: {exc}"
    if not op.effects:
        return f"{op.name} has no effects; every action changes at least one atom"
    problems: list[str] = []
    if unmet:
        problems.append(f"preconditions that do not hold before the action: {', '.join(map(str, unmet))}")
    successor = apply_effects(before, op)
    wrong = [e.atom for e in op.effects if (e.atom in successor) != (e.atom in after)]
    if wrong:
        listed = ", ".join(f"{a} ({'true' if a in after else 'false'} after)" for a in sorted(wrong))
        problems.append(f"effects that disagree with the next state: {listed}")
    if problems:
        return f"{op.name}: " + "; ".join(problems)
    return None


def build_world_model(
    states: Sequence[State],
    objects: Sequence[str],
    instruction: str,
    reasoner: Reasoner,
    predicates: PredicateSet = DEFAULT_PREDICATES,
    images: Sequence[Sequence[Image]] = (),
    max_tries: int = 3,
) -> SymbolicWorldModel:
    """Label and verify every transition of a demonstration; `images[i]` are keyframe i's views."""
    if max_tries < 1:
        raise ReasonerError(f"max_tries must be at least 1, got {max_tries}")
    if not states:
        raise ReasonerError("the demonstration has no states; record at least the reset keyframe")
    for state in states:
        predicates.check_all(state)
    kept, keyframes = merge_unchanged(states)
    typing = Typing(objects=frozenset(objects))
    operators: list[Operator] = []
    trace: list[LabelAttempt] = []
    for t in range(1, len(kept)):
        before, after = kept[t - 1], kept[t]
        views = (*images[keyframes[t - 1]], *images[keyframes[t]]) if len(images) > keyframes[t] else ()
        feedback = ""
        accepted: Operator | None = None
        for attempt in range(1, max_tries + 1):
            request = TransitionRequest(
                index=t,
                instruction=instruction,
                objects=tuple(objects),
                predicates=predicates,
                before=before,
                after=after,
                images=views,
                feedback=feedback,
                demonstration=kept,
            )
            try:
                op = reasoner.label_transition(request)
            except UNRECOVERABLE:
                raise
            except ReasonerError as exc:
                trace.append(LabelAttempt(t, attempt, None, f"reasoner error: {exc}"))
                feedback = f"the previous answer could not be used: {exc}"
                continue
            problem = check_transition(before, after, op, predicates, typing)
            if problem is None:
                trace.append(LabelAttempt(t, attempt, op, "verified"))
                accepted = op
                break
            trace.append(LabelAttempt(t, attempt, op, problem))
            feedback = problem
        if accepted is None:
            raise ReasonerError(
                f"transition {t} (keyframe {keyframes[t - 1]} -> {keyframes[t]}) could not be labelled in "
                f"{max_tries} tries; last problem: {trace[-1].verdict}"
            )
        operators.append(accepted)
    fallback = default_goal(kept, operators)
    proposed = reasoner.propose_goal(
        GoalRequest(instruction, tuple(objects), predicates, kept, tuple(operators), fallback)
    )
    goal = fallback if proposed is None else tuple(proposed)
    predicates.check_all(goal)
    return SymbolicWorldModel(
        instruction=instruction,
        objects=tuple(objects),
        states=kept,
        keyframes=keyframes,
        operators=tuple(operators),
        goal=goal,
        default_goal=fallback,
        trace=tuple(trace),
        predicates=predicates,
    )
