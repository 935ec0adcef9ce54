"""The JSON shape of each stage's answer: a pydantic model, and the strict JSON schema sent for it.

The fields mirror the sections of the plain-text answer, so one prompt serves both forms;
the strings inside (literals, operator blocks, code) are read by the same parsers.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from nesycr.errors import AnswerError


class Answer(BaseModel):
    model_config = ConfigDict(extra="ignore", frozen=True)

    rationale: str = Field("", description="Your reasoning, briefly, before the answer.")


class TransitionAnswer(Answer):
    action: str = Field(
        description="One CamelCase action name that says what was done, e.g. PickUpRedCube; "
        "'None' when the robot did not cause the step's changes (then [] for both lists)."
    )
    preconditions: list[str] = Field(
        description="Each precondition literal, one string each, e.g. '(GripperOpen)'; [] for none."
    )
    effects: list[str] = Field(description="Each effect literal, one string each; empty only for action 'None'.")


class StepLabel(TransitionAnswer):
    """One step's label within an answer for several steps: a `TransitionAnswer` with its step number."""

    step: int = Field(description="The number of the step this label is for.")


class TransitionsAnswer(Answer):
    steps: list[StepLabel] = Field(
        description="One label per step asked about, in step order, each an object with these fields:"
    )


class StateAnswer(Answer):
    atoms: list[str] = Field(description="Every ground atom that holds, one string each, e.g. '(OnTopOf a b)'.")


class GoalAnswer(Answer):
    keep_default: bool = Field(description="true to keep the proposed goal unchanged.")
    goal: list[str] = Field(description="The goal literals when keep_default is false, one string each; else [].")


class PatchAnswer(Answer):
    search: str = Field(description="The operator blocks to replace, copied exactly from the procedure.")
    replace: str = Field(description="The operator blocks to put in their place; '' deletes them.")


class CodeAnswer(Answer):
    code: str = Field(description="The whole Python program, without markdown fences; '' when you refuse a step.")
    cannot_realise: str = Field(
        "",
        description="'' when you write the program; else 'N: why' for the step N that no function can carry out.",
    )


class TextAnswer(Answer):
    answer: str = Field(description="The whole answer, written in the form the instructions above give for it.")


SCALARS: dict[Any, str] = {bool: "boolean", str: "string", int: "integer"}


def _kind(annotation: Any) -> dict[str, Any]:
    if annotation in SCALARS:
        return {"type": SCALARS[annotation]}
    items = getattr(annotation, "__args__", ())
    if getattr(annotation, "__origin__", None) is not list or len(items) != 1:
        raise TypeError(f"an answer field is a bool, str, int, or a list of one of them or of a model: {annotation}")
    (item,) = items
    if isinstance(item, type) and issubclass(item, BaseModel):
        return {"type": "array", "items": strict_schema(item)}
    return {"type": "array", "items": _kind(item)}


def strict_schema(model: type[BaseModel]) -> dict[str, Any]:
    """The schema OpenAI's strict structured output takes: every field required, nothing extra."""
    properties: dict[str, Any] = {
        name: {**_kind(info.annotation), "description": info.description or ""}
        for name, info in model.model_fields.items()
    }
    return {
        "type": "object",
        "properties": properties,
        "required": list(properties),
        "additionalProperties": False,
    }


def field_guide(model: type[BaseModel], indent: str = "") -> str:
    """One line per field, for the prompt of the JSON forms; a list of objects has its fields below it."""
    lines = []
    for name, info in model.model_fields.items():
        lines.append(f'{indent}- "{name}": {info.description}')
        (item,) = getattr(info.annotation, "__args__", (None,))
        if isinstance(item, type) and issubclass(item, BaseModel):
            lines.append(field_guide(item, indent + "  "))
    return "\n".join(lines)


def validate(model: type[Answer], data: dict[str, Any]) -> Any:
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        problems = "; ".join(f"field {'.'.join(map(str, e['loc'])) or '(object)'}: {e['msg']}" for e in exc.errors())
        raise AnswerError(f"the JSON answer does not have the fields asked for: {problems}") from None
