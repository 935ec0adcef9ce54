"""Symbolic world model construction from one demonstration (the paper's B.4.1).

The states s0..sT come from the state observer. A keyframe whose state equals the one
before it (a motion that changed no atom) is merged into the next transition: it is
dropped before labelling, because an operator's effects may never be empty, and
`keyframes` records which recorded keyframe each kept state is. For every remaining
transition the reasoner names one operator; the symbolic tool checks that its
preconditions hold in s(t-1) and that its effects turn s(t-1) into s(t) on every atom
they touch. A failed check goes back to the reasoner with the mismatch, up to
`max_tries` answers per transition; then construction fails with `ReasonerError`.

A world model can be rebuilt with `refusals`: operators the code writer could not realise
(a side effect of the demonstration taught as an action, a lid that only sagged). Each
transition labelled with a refused operator is asked again with the refusal, for an operator
of the robot's own action; when no other reading verifies, the transition is merged into its
neighbour (its state is dropped, so the change joins the next action). A step the labeller
reads as none of the robot's doing (`NoRobotAction`: an apple that rolled, a lid the arm
brushed) is joined to its neighbour the same way, without a refusal first. An operator that
sets a relation between objects its step did not handle (`side_effects.brushed`: an orange a
drawer push knocked off a lid) is asked again at once, as if refused, for the step's own
action. Each repair is kept in `SymbolicWorldModel.repairs` with its reason.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from nesycr.errors import UNRECOVERABLE, NoRobotAction, ReasonerError, SymbolicError
from nesycr.methods.goal import default_goal
from nesycr.methods.relation_filter import steady_relations
from nesycr.methods.side_effects import brushed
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
class Refusal:
    """The code writer could not realise `operator`, for `reason`."""

    operator: str
    reason: str
    effects: tuple[str, ...] = ()
    """The refused operator's effects as text; empty: every operator of that name."""

    def matches(self, op: Operator) -> bool:
        return op.name == self.operator and (not self.effects or self.effects == tuple(map(str, op.effects)))


@dataclass(frozen=True)
class ModelRepair:
    """What the world model changed after a refusal: "relabelled" or "merged", and why."""

    kind: str
    keyframe: int
    """The recorded keyframe that ends the repaired transition."""
    refused: str
    replacement: str
    """The operator that now stands for the step; empty after a merge, whose step is labelled afresh."""
    reason: str

    def __str__(self) -> str:
        into = f" as {self.replacement}" if self.replacement else " into its neighbour"
        return f"keyframe {self.keyframe}: {self.refused} {self.kind}{into} ({self.reason})"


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
    repairs: tuple[ModelRepair, ...] = ()
    relation_fixes: int = 0
    """Relation readings that flickered while nothing handled their objects, read as their neighbours say."""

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


class _Labeller:
    """Labels one transition at a time, re-asking with the symbolic check's verdict."""

    def __init__(
        self,
        instruction: str,
        objects: Sequence[str],
        reasoner: Reasoner,
        predicates: PredicateSet,
        images: Sequence[Sequence[Image]],
        max_tries: int,
    ) -> None:
        self.instruction = instruction
        self.objects = tuple(objects)
        self.reasoner = reasoner
        self.predicates = predicates
        self.images = images
        self.max_tries = max_tries
        self.typing = Typing(objects=frozenset(objects))
        self.trace: list[LabelAttempt] = []

    def _views(self, t: int, keyframes: Sequence[int]) -> tuple[Image, ...]:
        """Step t's views before and after, each captioned with the step, so the recording's own keyframe
        numbers (which skip the moments merged for changing nothing) cannot be mistaken for step numbers."""
        if len(self.images) <= keyframes[t]:
            return ()
        return tuple(
            Image(f"step {t}, {phase} the action ({image.caption} of the recording)", image.png)
            for phase, frame in (("before", keyframes[t - 1]), ("after", keyframes[t]))
            for image in self.images[frame]
        )

    def _state_views(self, keyframes: Sequence[int]) -> tuple[tuple[Image, ...], ...]:
        if not keyframes or len(self.images) <= max(keyframes):
            return ()
        return tuple(tuple(self.images[frame]) for frame in keyframes)

    def label(
        self,
        t: int,
        states: Sequence[State],
        keyframes: Sequence[int],
        refused: tuple[Operator, ...] = (),
        why: str = "",
    ) -> Operator:
        """Name step t; with `refused`, an operator other than those, for the reason `why` (by
        default, that the code writer could not realise them)."""
        before, after = states[t - 1], states[t]
        views = self._views(t, keyframes)
        feedback = (
            (why or "; ".join(f"the code writer could not realise {op.name}" for op in refused))
            + ": name the robot's own action in this step, leaving out what merely settled or was brushed"
            if refused
            else ""
        )
        for attempt in range(1, self.max_tries + 1):
            request = TransitionRequest(
                index=t,
                instruction=self.instruction,
                objects=self.objects,
                predicates=self.predicates,
                before=before,
                after=after,
                images=views,
                feedback=feedback,
                demonstration=tuple(states),
                views=self._state_views(keyframes),
                refused=refused,
            )
            try:
                op = self.reasoner.label_transition(request)
            except UNRECOVERABLE:
                raise
            except NoRobotAction:
                raise
            except ReasonerError as exc:
                self.trace.append(LabelAttempt(t, attempt, None, f"reasoner error: {exc}"))
                feedback = f"the previous answer could not be used: {exc}"
                continue
            problem = check_transition(before, after, op, self.predicates, self.typing)
            if problem is None and any(op.effects == old.effects for old in refused):
                problem = f"{op.name} has the effects of an operator the code writer refused"
            if problem is None:
                self.trace.append(LabelAttempt(t, attempt, op, "verified"))
                return op
            self.trace.append(LabelAttempt(t, attempt, op, problem))
            feedback = problem
        raise ReasonerError(
            f"transition {t} (keyframe {keyframes[t - 1]} -> {keyframes[t]}) could not be labelled in "
            f"{self.max_tries} tries; last problem: {self.trace[-1].verdict}"
        )


def _side_effects(op: Operator, before: State, after: State) -> str:
    """Why `op` teaches a side effect as an effect ("" when it does not): the brushed relations it sets."""
    side = brushed(before, after)
    taught = sorted((lit for lit in op.effects if lit.atom in side), key=str)
    if not taught:
        return ""
    objects = sorted({x for lit in taught for x in lit.atom.args})
    return (
        f"{op.name} changes {', '.join(map(str, taught))}, but the step's action held, opened or closed none "
        f"of {', '.join(objects)}: a side effect of the demonstration (an object brushed or knocked)"
    )


NO_ACTION_LABEL = "(no robot action)"
"""What a repair names for a step the labeller said the robot did not cause."""


def build_world_model(
    states: Sequence[State],
    objects: Sequence[str],
    instruction: str,
    reasoner: Reasoner,
    predicates: PredicateSet = DEFAULT_PREDICATES,
    images: Sequence[Sequence[Image]] = (),
    max_tries: int = 3,
    refusals: Sequence[Refusal] = (),
) -> SymbolicWorldModel:
    """Label and verify every transition of a demonstration; `images[i]` are keyframe i's views."""
    if max_tries < 1:
        raise ReasonerError(f"max_tries must be at least 1, got {max_tries}")
    if not states:
        raise ReasonerError("the demonstration has no states; record at least the reset keyframe")
    for state in states:
        predicates.check_all(state)
    steady, relation_fixes = steady_relations(states)
    kept_states, kept_keyframes = merge_unchanged(steady)
    kept, keyframes = list(kept_states), list(kept_keyframes)
    labeller = _Labeller(instruction, objects, reasoner, predicates, images, max_tries)
    operators: list[Operator] = []
    repairs: list[ModelRepair] = []
    t = 1

    def merge(name: str, reason: str) -> None:
        """Join step t to its neighbour: the next one, or for the last step the one before it."""
        nonlocal t
        if len(kept) < 3:
            raise ReasonerError(
                f"the step to keyframe {keyframes[t]} ({name}) must be joined to a neighbour ({reason}), "
                "but the demonstration has no other step"
            )
        drop = t if t + 1 < len(kept) else t - 1
        if drop == t - 1:
            operators.pop()
            t -= 1
        repairs.append(ModelRepair("merged", keyframes[drop], name, "", reason))
        del kept[drop], keyframes[drop]

    while t < len(kept):
        try:
            op = labeller.label(t, kept, keyframes)
        except NoRobotAction as exc:
            merge(NO_ACTION_LABEL, exc.reason)
            continue
        refusal = next((r for r in refusals if r.matches(op)), None)
        side = _side_effects(op, kept[t - 1], kept[t])
        if refusal is None and not side:
            operators.append(op)
            t += 1
            continue
        reason = refusal.reason if refusal is not None else side
        try:
            again = labeller.label(t, kept, keyframes, refused=(op,), why="" if refusal is not None else side)
            still = _side_effects(again, kept[t - 1], kept[t])
            if still:
                raise ReasonerError(f"{again.name}: {still}")
        except UNRECOVERABLE:
            raise
        except ReasonerError as exc:
            why = str(exc)
        else:
            repairs.append(ModelRepair("relabelled", keyframes[t], op.name, again.name, reason))
            operators.append(again)
            t += 1
            continue
        merge(op.name, f"{reason}; no other reading: {why}")
    fallback = default_goal(kept, operators)
    proposed = reasoner.propose_goal(
        GoalRequest(instruction, tuple(objects), predicates, tuple(kept), tuple(operators), fallback)
    )
    goal = fallback if proposed is None else tuple(proposed)
    predicates.check_all(goal)
    return SymbolicWorldModel(
        instruction=instruction,
        objects=tuple(objects),
        states=tuple(kept),
        keyframes=tuple(keyframes),
        operators=tuple(operators),
        goal=goal,
        default_goal=fallback,
        trace=tuple(labeller.trace),
        predicates=predicates,
        repairs=tuple(repairs),
        relation_fixes=relation_fixes,
    )
