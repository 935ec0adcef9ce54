"""Neurosymbolic counterfactual adaptation (the paper's B.4.2).

From the counterfactual initial state, the symbolic tool rolls the procedure forward and
flags the first action whose preconditions fail (or, when every action runs, the goal
literals still unmet). The reasoner proposes one SEARCH/REPLACE patch for it; the patch is
applied at the occurrence nearest the failing action and the result is verified by the
next rollout. Every reasoner call spends one unit of the exploration budget, including
answers that fail or patches that do not parse or apply: those are recorded with the
reason and shown to the reasoner in the next request, never silently ignored. The loop
stops when the rollout is valid and the goal holds, or when the budget is spent.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from nesycr.embodiment import Embodiment
from nesycr.errors import UNRECOVERABLE, PatchError, ReasonerError, SymbolicError
from nesycr.methods.patching import apply_patch
from nesycr.methods.world_model import SymbolicWorldModel
from nesycr.reasoning.protocol import APPLIED, Image, PatchAttempt, PatchRequest, Reasoner
from nesycr.symbolic.atoms import Literal, State
from nesycr.symbolic.execution import Rollout, Typing, rollout
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.patch import Patch


@dataclass(frozen=True)
class AdaptationStep:
    """One exploration: what was inconsistent, what the reasoner proposed, and the verdict."""

    iteration: int
    failing_index: int | None
    """Index of the first inconsistent action; None when the procedure ran but missed the goal."""
    failing: str | None
    violated: tuple[Literal, ...]
    unmet_goal: tuple[Literal, ...]
    patch: Patch | None
    verdict: str
    """Starts with "applied" when the patch went in; otherwise says why it was refused."""

    @property
    def applied(self) -> bool:
        return self.verdict.startswith(APPLIED)


@dataclass(frozen=True)
class AdaptationResult:
    procedure: tuple[Operator, ...]
    trace: tuple[AdaptationStep, ...]
    budget: int
    used: int
    converged: bool
    final: Rollout

    @property
    def errors(self) -> int:
        """Explorations whose answer could not be used (reasoner error, unparsable or unmatched patch)."""
        return sum(not step.applied for step in self.trace)

    @property
    def exhausted(self) -> bool:
        return not self.converged and self.used >= self.budget


def _kind(error: Exception) -> str:
    if isinstance(error, ReasonerError):
        return "reasoner error"
    if isinstance(error, PatchError):
        return "patch error"
    return "symbolic error"


def describe(result: Rollout) -> str:
    if result.failed is not None:
        return f"now fails at action {result.failed_index} ({result.failed.name})"
    if result.unmet_goal:
        return f"runs through but misses the goal {', '.join(map(str, result.unmet_goal))}"
    return "runs through and reaches the goal"


def adapt(
    world_model: SymbolicWorldModel,
    target_state: State,
    target_objects: Sequence[str],
    embodiment: Embodiment,
    reasoner: Reasoner,
    budget: int,
    *,
    images: Sequence[Image] = (),
) -> AdaptationResult:
    """Adapt the demonstrated procedure to the target until it is consistent and reaches the goal."""
    if budget < 0:
        raise ReasonerError(f"the exploration budget must be 0 or more, got {budget}")
    objects = tuple(target_objects)
    typing = Typing(objects=frozenset(objects))
    goal = world_model.goal
    procedure = world_model.operators
    trace: list[AdaptationStep] = []
    history: list[PatchAttempt] = []
    current = rollout(target_state, procedure, goal, typing)
    while not current.success and len(trace) < budget:
        failing = current.failed_index
        request = PatchRequest(
            instruction=world_model.instruction,
            objects=objects,
            predicates=world_model.predicates,
            embodiment=embodiment,
            executed=current.executed,
            failing=current.failed,
            remaining=current.remaining,
            state=current.state,
            violated=current.violated,
            goal=goal,
            unmet_goal=current.unmet_goal,
            demonstration=world_model.operators,
            history=tuple(history),
            images=tuple(images),
            states=current.states,
        )
        patch: Patch | None = None
        try:
            patch = reasoner.propose_patch(request)
            anchor = len(procedure) if failing is None else failing
            patched = apply_patch(procedure, patch, anchor, world_model.predicates).procedure
            following = rollout(target_state, patched, goal, typing)
        except UNRECOVERABLE:
            raise
        except (ReasonerError, PatchError, SymbolicError) as exc:
            verdict = f"{_kind(exc)}: {exc}"
        else:
            verdict = f"{APPLIED}; {describe(following)}"
            procedure, current = patched, following
        trace.append(
            AdaptationStep(
                iteration=len(trace) + 1,
                failing_index=failing,
                failing=None if request.failing is None else request.failing.name,
                violated=request.violated,
                unmet_goal=request.unmet_goal,
                patch=patch,
                verdict=verdict,
            )
        )
        history.append(PatchAttempt(patch, verdict))
    return AdaptationResult(
        procedure=procedure,
        trace=tuple(trace),
        budget=budget,
        used=len(trace),
        converged=current.success,
        final=current,
    )
