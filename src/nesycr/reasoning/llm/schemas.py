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


def strict_schema(model: type[Answer]) -> dict[str, Any]:
    """The schema OpenAI's strict structured output takes: every field required, nothing extra."""
    properties: dict[str, Any] = {}
    for name, info in model.model_fields.items():
        annotation = info.annotation
        if annotation is bool:
            kind: dict[str, Any] = {"type": "boolean"}
        elif annotation is str:
            kind = {"type": "string"}
        else:
            kind = {"type": "array", "items": {"type": "string"}}
        properties[name] = {**kind, "description": info.description or ""}
    return {
        "type": "object",
        "properties": properties,
        "required": list(properties),
        "additionalProperties": False,
    }


def field_guide(model: type[Answer]) -> str:
    """One line per field, for the prompt of the JSON forms."""
    return "\n".join(f'- "{name}": {info.description}' for name, info in model.model_fields.items())


def validate(model: type[Answer], data: dict[str, Any]) -> Any:
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        problems = "; ".join(f"field {'.'.join(map(str, e['loc'])) or '(object)'}: {e['msg']}" for e in exc.errors())
        raise AnswerError(f"the JSON answer does not have the fields asked for: {problems}") from None
