"""`OfflineReasoner`: the deterministic, network-free stand-in for the VLM.

It works from the symbolic states and the object list alone: it never reads task names,
configuration fields or the expert's script, and renaming every object renames its answers
and changes nothing else. It is a reasoner for the benchmark's tabletop vocabulary, not a
general one, and reports are expected to say so.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Iterable, Mapping

from nesycr.errors import ReasonerError
from nesycr.reasoning.offline.domain import propose_domain
from nesycr.reasoning.offline.families import Family, family_of, state_family
from nesycr.reasoning.offline.labelling import label
from nesycr.reasoning.offline.library import library
from nesycr.reasoning.offline.lifting import lift_all
from nesycr.reasoning.offline.repair import (
    Repair,
    SearchContext,
    embodiment_repair,
    goal_repair,
    insertion_repair,
    pool,
    redundancy_repair,
    subgoal_repair,
    substitute_repair,
)
from nesycr.reasoning.offline.roles import Roles, infer_roles, operator_changes, state_changes
from nesycr.reasoning.offline.search import DEFAULT_EFFORT, Effort, distinct, ground, ground_library, typed_pools
from nesycr.reasoning.protocol import (
    STAGES,
    CodeRequest,
    DomainRequest,
    GoalRequest,
    ObservationRequest,
    PatchRequest,
    StageUsage,
    TransitionRequest,
)
from nesycr.symbolic.atoms import Literal, State
from nesycr.symbolic.execution import Typing
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.patch import Patch
from nesycr.symbolic.text import format_operators

CODEGEN_MODULE = "nesycr.reasoning.offline.codegen"


class OfflineReasoner:
    """Rule-based labelling, role-typed lifting and bounded repair search (see the package docs)."""

    name = "offline"
    reads_images = False

    def __init__(self, max_depth: int = 4, effort: int = DEFAULT_EFFORT, deep_depth: int = 8) -> None:
        if max_depth < 1:
            raise ReasonerError(f"max_depth must be at least 1, got {max_depth}")
        if deep_depth < max_depth:
            raise ReasonerError(f"deep_depth must be at least max_depth ({max_depth}), got {deep_depth}")
        if effort < 1:
            raise ReasonerError(f"effort must be at least 1 state, got {effort}")
        self.max_depth = max_depth
        self.deep_depth = deep_depth
        """A second pass, only when no repair of `max_depth` actions exists: a closed lid under the
        held fruit takes eight (set the fruit down, open with the handle, let go, take it again)."""
        self.effort = effort
        self._usage: dict[str, StageUsage] = {stage: StageUsage() for stage in STAGES}
        self._labelling_roles: tuple[tuple[object, ...], Roles] | None = None
        """Roles of the demonstration being labelled, reused across its transitions."""
        self._unanswered: dict[tuple[object, ...], str] = {}
        """Requests the search found no repair for: being deterministic, it would fail again."""

    def _count(self, stage: str, started: float, failed: bool = False) -> None:
        spent = StageUsage(calls=1, seconds=time.perf_counter() - started, failures=int(failed))
        self._usage[stage] = self._usage.get(stage, StageUsage()) + spent

    def usage(self) -> Mapping[str, StageUsage]:
        return dict(self._usage)

    # ------------------------------------------------------------------ stages

    def label_transition(self, request: TransitionRequest) -> Operator:
        started = time.perf_counter()
        try:
            demo = request.demonstration or (request.before, request.after)
            key = (request.objects, demo)
            if self._labelling_roles is None or self._labelling_roles[0] != key:
                facts = [*demo, request.before, request.after]
                self._labelling_roles = (key, infer_roles(request.objects, facts, state_changes(demo)))
            roles = self._labelling_roles[1]
            op = label(request.before, request.after, roles, demo, own_action_only=bool(request.refused))
            request.predicates.check_all([*op.preconditions, *op.effects])
        except ReasonerError:
            self._count("label_transition", started, failed=True)
            raise
        self._count("label_transition", started)
        return op

    def translate_observation(self, request: ObservationRequest) -> State:
        """The reference (observer) state, checked against the predicates: it has no eyes."""
        started = time.perf_counter()
        if request.reference_state is None:
            self._count("translate_observation", started, failed=True)
            raise ReasonerError(
                f"the offline reasoner cannot read images: observation for {request.purpose!r} came without "
                "a reference_state; run with the simulator's observer or use the 'llm' reasoner"
            )
        request.predicates.check_all(request.reference_state)
        self._count("translate_observation", started)
        return request.reference_state

    def propose_goal(self, request: GoalRequest) -> tuple[Literal, ...] | None:
        """Keeps the default goal (None): the states carry no more evidence than it already uses."""
        started = time.perf_counter()
        self._count("propose_goal", started)
        return None

    def propose_patch(self, request: PatchRequest) -> Patch:
        """A repair for the first inconsistency (see `repair`); the same unanswerable question fails fast."""
        started = time.perf_counter()
        key = (request.executed, request.failing, request.remaining, request.state, request.violated)
        try:
            if key in self._unanswered:
                raise ReasonerError(f"{self._unanswered[key]} (the same request as before)")
            repair = self._repair(request)
        except ReasonerError as exc:
            self._unanswered.setdefault(key, str(exc))
            self._count("propose_patch", started, failed=True)
            raise
        self._count("propose_patch", started)
        return Patch(format_operators(repair.search), format_operators(repair.replace), repair.rationale)

    def write_code(self, request: CodeRequest) -> str:
        started = time.perf_counter()
        try:
            module = importlib.import_module(CODEGEN_MODULE)
        except ModuleNotFoundError as exc:
            self._count("write_code", started, failed=True)
            raise ReasonerError(
                f"offline code synthesis is not available: {CODEGEN_MODULE} could not be imported ({exc})"
            ) from exc
        try:
            program: str = module.write_program(request)
        except ReasonerError:
            self._count("write_code", started, failed=True)
            raise
        self._count("write_code", started)
        return program

    def propose_domain(self, request: DomainRequest) -> tuple[Operator, ...]:
        """LLM-DM's domain: the demonstration lifted, widened by each refinement (`offline.domain`)."""
        started = time.perf_counter()
        try:
            actions = propose_domain(request)
        except ReasonerError:
            self._count("propose_domain", started, failed=True)
            raise
        self._count("propose_domain", started)
        return actions

    # ------------------------------------------------------------------ repair

    def roles_for(self, request: PatchRequest) -> Roles:
        procedure = (*request.executed, *(() if request.failing is None else (request.failing,)), *request.remaining)
        facts: list[Iterable[object]] = [request.state, *request.states, request.goal]
        facts.extend(op.preconditions + op.effects for op in (*request.demonstration, *procedure))
        return infer_roles(request.objects, facts, operator_changes((*request.demonstration, *procedure)))

    def _repair(self, request: PatchRequest) -> Repair:
        procedure = (*request.executed, *(() if request.failing is None else (request.failing,)), *request.remaining)
        failing = len(request.executed) if request.failing is not None else len(procedure)
        if request.states and len(request.states) != len(request.executed) + 1:
            raise ReasonerError(
                f"patch request has {len(request.states)} rollout states for "
                f"{len(request.executed)} executed action(s); give one state before each "
                "executed action and the current one, or none"
            )
        states = dict(enumerate(request.states)) if request.states else {}
        states[len(request.executed)] = request.state
        family = state_family(request.state) or family_of(request.embodiment)
        if request.failing is not None:
            found = embodiment_repair(procedure, failing, request.violated, family)
            if found:
                return found
            found = redundancy_repair(procedure, failing, states)
            if found:
                return found
        roles = self.roles_for(request)
        targets = request.violated if request.failing is not None else request.unmet_goal
        seeds = {a for lit in targets for a in lit.atom.args}
        if request.failing is not None:
            seeds |= request.failing.objects
        objects = pool(roles, request.state, seeds)
        actions = self._actions(roles, family, objects, request)
        typing = Typing(objects=frozenset(request.objects))
        spent = False
        for depth in sorted({self.max_depth, self.deep_depth}):
            # Shallow first, over every strategy, so a short repair is never passed over for a
            # long one that an earlier strategy happens to find first.
            ctx = SearchContext(
                procedure=procedure,
                failing=failing,
                states=states,
                actions=actions,
                typing=typing,
                max_depth=depth,
                effort=Effort(self.effort),
            )
            found = self._search(ctx, request)
            if found:
                return found
            spent = ctx.effort.spent
        what = (
            f"the violated preconditions {', '.join(map(str, request.violated))} of {request.failing.name}"
            if request.failing is not None
            else f"the unmet goal {', '.join(map(str, request.unmet_goal))}"
        )
        cut = f" before the search effort of {self.effort} states ran out" if spent else ""
        raise ReasonerError(
            f"no repair of at most {self.deep_depth} action(s) restores {what}{cut} "
            f"(searched over {', '.join(roles.sort(objects))}); raise deep_depth or use the 'llm' reasoner"
        )

    @staticmethod
    def _search(ctx: SearchContext, request: PatchRequest) -> Repair | None:
        if request.failing is None:
            return goal_repair(ctx, request.unmet_goal)
        violated = request.violated
        return insertion_repair(ctx, violated) or substitute_repair(ctx) or subgoal_repair(ctx, violated)

    def _actions(self, roles: Roles, family: Family, objects: set[str], request: PatchRequest) -> tuple[Operator, ...]:
        """Library and demonstrated schemas grounded over the pool, duplicates dropped, order kept."""
        pools = typed_pools(roles, objects)
        out = ground_library(library(family), roles, pools)
        for schema in lift_all(request.demonstration, roles):
            out.extend(ground(schema, pools))
        return tuple(distinct(out))
