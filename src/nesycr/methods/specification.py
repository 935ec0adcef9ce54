"""The task specification every method hands to code synthesis, and its JSON form.

It carries the source instruction, the target's objects and end effector, the full
adapted operators (not only their names, unlike the reference), the goal, and the
adaptation trace: each violation, patch and verdict, and how much budget was spent.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

from pydantic import BaseModel, ConfigDict, ValidationError

from nesycr.embodiment import Embodiment
from nesycr.errors import ConfigError, ParseError
from nesycr.methods.adaptation import AdaptationStep
from nesycr.symbolic.atoms import Literal
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.patch import Patch
from nesycr.symbolic.text import parse_condition, parse_literal

FORMAT = "nesycr-task-specification"
VERSION = 1


@dataclass(frozen=True)
class TaskSpecification:
    instruction: str
    objects: tuple[str, ...]
    """The target scene's objects."""
    embodiment: Embodiment
    procedure: tuple[Operator, ...]
    goal: tuple[Literal, ...] = ()
    trace: tuple[AdaptationStep, ...] = ()
    budget: int = 0
    budget_used: int = 0
    converged: bool = True
    """The adapted procedure is consistent in the target and reaches the goal (symbolically)."""
    method: str = ""
    demonstrated: tuple[Operator, ...] = ()
    """The procedure of the demonstration's world model, before adaptation: what `procedure` changed."""
    demonstrated_keyframes: tuple[int, ...] = ()
    """For each demonstrated operator, the recorded keyframe its transition ends at (merges skip some)."""
    model_repairs: tuple[str, ...] = ()
    """How the world model was mended after the code writer refused an operator, one line each."""
    planner_seconds: float = 0.0
    """Time spent in a classical planner (LLM-DM's Fast Downward); part of the symbolic time."""

    def to_json(self) -> str:
        return _SpecModel.from_spec(self).model_dump_json(indent=2)

    @classmethod
    def from_json(cls, text: str, source: str = "<json>") -> TaskSpecification:
        try:
            model = _SpecModel.model_validate(json.loads(text))
        except (ValueError, ValidationError) as exc:
            raise ConfigError(f"{source}: not a task specification: {exc}") from exc
        try:
            return model.to_spec(source)
        except ParseError as exc:
            raise ConfigError(f"{source}: a literal in the task specification does not parse: {exc}") from exc


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class _OperatorModel(_Strict):
    name: str
    description: str = ""
    preconditions: list[str]
    effects: list[str]

    @classmethod
    def of(cls, op: Operator) -> _OperatorModel:
        return cls(
            name=op.name,
            description=op.description,
            preconditions=[str(c) for c in op.preconditions],
            effects=[str(e) for e in op.effects],
        )

    def to_operator(self, source: str) -> Operator:
        return Operator(
            self.name,
            tuple(parse_condition(c, source=source) for c in self.preconditions),
            tuple(parse_literal(e, source=source) for e in self.effects),
            self.description,
        )


class _PatchModel(_Strict):
    search: str
    replace: str
    rationale: str = ""


class _StepModel(_Strict):
    iteration: int
    failing_index: int | None
    failing: str | None
    violated: list[str]
    unmet_goal: list[str]
    patch: _PatchModel | None
    verdict: str

    @classmethod
    def of(cls, step: AdaptationStep) -> _StepModel:
        patch = step.patch
        return cls(
            iteration=step.iteration,
            failing_index=step.failing_index,
            failing=step.failing,
            violated=[str(v) for v in step.violated],
            unmet_goal=[str(v) for v in step.unmet_goal],
            patch=None
            if patch is None
            else _PatchModel(search=patch.search, replace=patch.replace, rationale=patch.rationale),
            verdict=step.verdict,
        )

    def to_step(self, source: str) -> AdaptationStep:
        patch = None if self.patch is None else Patch(self.patch.search, self.patch.replace, self.patch.rationale)
        return AdaptationStep(
            iteration=self.iteration,
            failing_index=self.failing_index,
            failing=self.failing,
            violated=tuple(parse_literal(v, source=source) for v in self.violated),
            unmet_goal=tuple(parse_literal(v, source=source) for v in self.unmet_goal),
            patch=patch,
            verdict=self.verdict,
        )


class _SpecModel(_Strict):
    format: str = FORMAT
    version: int = VERSION
    method: str
    instruction: str
    objects: list[str]
    embodiment: Embodiment
    procedure: list[_OperatorModel]
    goal: list[str]
    trace: list[_StepModel]
    budget: int
    budget_used: int
    converged: bool
    demonstrated: list[_OperatorModel] = []
    demonstrated_keyframes: list[int] = []
    model_repairs: list[str] = []
    planner_seconds: float = 0.0

    @classmethod
    def from_spec(cls, spec: TaskSpecification) -> _SpecModel:
        return cls(
            method=spec.method,
            instruction=spec.instruction,
            objects=list(spec.objects),
            embodiment=spec.embodiment,
            procedure=[_OperatorModel.of(op) for op in spec.procedure],
            goal=[str(g) for g in spec.goal],
            trace=[_StepModel.of(s) for s in spec.trace],
            budget=spec.budget,
            budget_used=spec.budget_used,
            converged=spec.converged,
            demonstrated=[_OperatorModel.of(op) for op in spec.demonstrated],
            demonstrated_keyframes=list(spec.demonstrated_keyframes),
            model_repairs=list(spec.model_repairs),
            planner_seconds=spec.planner_seconds,
        )

    def to_spec(self, source: str) -> TaskSpecification:
        if self.format != FORMAT or self.version != VERSION:
            raise ConfigError(
                f"{source}: format {self.format!r} version {self.version} is not {FORMAT!r} version {VERSION}"
            )
        return TaskSpecification(
            instruction=self.instruction,
            objects=tuple(self.objects),
            embodiment=self.embodiment,
            procedure=tuple(op.to_operator(source) for op in self.procedure),
            goal=tuple(parse_literal(g, source=source) for g in self.goal),
            trace=tuple(s.to_step(source) for s in self.trace),
            budget=self.budget,
            budget_used=self.budget_used,
            converged=self.converged,
            method=self.method,
            demonstrated=tuple(op.to_operator(source) for op in self.demonstrated),
            demonstrated_keyframes=tuple(self.demonstrated_keyframes),
            model_repairs=tuple(self.model_repairs),
            planner_seconds=self.planner_seconds,
        )
