"""A stand-in model: the offline reasoner answering the VLM path's requests as a model would.

`--reasoner llm --model standin` runs the whole VLM path at scale with no key and no server:
every request goes through the openai SDK to an in-process HTTP transport, which reads the
rendered prompt (its text only, what a model sees), reasons with the offline reasoner over
what the prompt shows, and writes the answer in the text or JSON form the request asks for.
The VLM path then reads it with its own parsers, re-asks included. Where the prompt leaves
out something the offline reasoner would use, the stand-in goes without it, so a difference
from the offline reasoner's results points at the prompt.

Token counts are estimated from the rendered messages (`estimate_tokens`), so a stand-in run
measures what its prompts cost; the stand-in answers NeSyCR's stages only.
"""

from __future__ import annotations

import base64
import json
import math
import re
import sys
from collections.abc import Callable, Mapping
from dataclasses import replace
from typing import Any, TypeVar

from nesycr.embodiment import Embodiment
from nesycr.errors import NesycrError, OperatorRefused, ParseError, ReasonerError, SymbolicError
from nesycr.reasoning.llm.request import png_size
from nesycr.reasoning.llm.settings import STANDIN_MODEL
from nesycr.reasoning.llm.stages import KINDS_LABEL, UNCHANGED_STATE, patch_procedure
from nesycr.reasoning.protocol import CodeRequest, GoalRequest, PatchRequest, TransitionRequest
from nesycr.symbolic.atoms import Literal, State
from nesycr.symbolic.execution import rollout
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.predicates import DEFAULT_PREDICATES
from nesycr.symbolic.text import parse_literal, parse_operators, parse_state

__all__ = ["STANDIN_MODEL", "answer", "completion_body", "estimate_tokens", "http_client", "request_tokens", "section"]

STANDIN_URL = "http://standin.invalid/v1"
"""Where the SDK believes it sends: the in-process transport answers before any socket opens."""

STAGE_OPENINGS: Mapping[str, str] = {
    "You label robot actions": "label_transition",
    "You turn what a robot's cameras see": "translate_observation",
    "You prepare the counterfactual initial state": "translate_target",
    "You state the goal": "propose_goal",
    "You repair a robot's action plan": "propose_patch",
    "You write Python programs": "write_code",
}
"""How the stand-in tells the stage: the first words of each stage's system prompt."""

REFUSAL_MARK = "the code writer could not realise "
"""How the world-model stage tells the labeller that an operator it named was refused."""

IMAGE_BASE_TOKENS = 85
IMAGE_TILE_TOKENS = 170
"""A vision model's cost of one image: the base alone at low detail; at high detail, the base plus
one share per 512-pixel tile after the image is fitted within 2048 x 2048 and its shorter side
brought to at most 768."""


T = TypeVar("T")


class StandInError(ReasonerError):
    """The stand-in could not read a request: the prompt no longer carries what it reads."""


# ---------------------------------------------------------------- reading the prompt


def _message_text(message: Mapping[str, Any]) -> str:
    content = message["content"]
    if isinstance(content, str):
        return content
    return "\n".join(str(part["text"]) for part in content if part.get("type") == "text")


def section(text: str, label: str) -> str:
    """The lines after a `label` line, up to a blank line that is followed by the next label.

    Labels and questions end in ':', '?' or '.'; operator names and literal lines never do, so
    the blank lines between operator blocks stay inside the section.
    """
    marker = label + "\n"
    if marker not in text:
        raise StandInError(f"the prompt has no {label!r} section")
    rest = text[text.index(marker) + len(marker) :]
    end = re.search(r"\n\n(?=[^\n]*[:?.](\n|$))", rest)
    return (rest[: end.start()] if end else rest).strip()


def _line(text: str, label: str) -> str:
    found = re.search(rf"^{re.escape(label)} (.*)$", text, re.MULTILINE)
    if found is None:
        raise StandInError(f"the prompt has no {label!r} line")
    return found.group(1).strip()


def _read(parse: Callable[[str], T], text: str) -> T:
    """`parse(text)`, a failure of which is the stand-in's: the prompt shows something it cannot read."""
    try:
        return parse(text)
    except (ParseError, SymbolicError) as exc:
        raise StandInError(f"the stand-in cannot read a section of the prompt: {exc}") from exc


def _state(text: str) -> State:
    return frozenset() if text == "None" else _read(parse_state, text)


def _literals(text: str) -> tuple[Literal, ...]:
    if text == "None":
        return ()
    return tuple(_read(parse_literal, line[2:]) for line in text.splitlines() if line.startswith("- "))


def _operators(text: str) -> tuple[Operator, ...]:
    return () if text.startswith("None") else _read(parse_operators, text)


def _change_line(line: str) -> tuple[frozenset[Any], frozenset[Any]]:
    added: set[Any] = set()
    removed: set[Any] = set()
    for part in line.split("; "):
        if part.startswith("(+) "):
            added.add(_read(parse_literal, part[4:]).atom)
        elif part.startswith("(-) "):
            removed.add(_read(parse_literal, part[4:]).atom)
    return frozenset(added), frozenset(removed)


def _demonstration(text: str, index: int, before: State) -> tuple[State, ...]:
    """The states of the steps the prompt shows, rebuilt from step `index`'s state and each step's changes."""
    found = re.search(
        r"^What (each step of the whole demonstration|steps \d+ to \d+ of the demonstration's \d+) "
        r"changed, for context:$",
        text,
        re.MULTILINE,
    )
    if found is None:
        return ()
    steps = {
        int(number): _change_line(line)
        for number, line in re.findall(r"^Step (\d+): (.*)$", section(text, found.group(0)), re.MULTILINE)
    }
    states = [before]
    for step in range(index - 1, min(steps) - 1, -1):
        added, removed = steps[step]
        states.insert(0, (states[0] - added) | removed)
    for step in range(index, max(steps) + 1):
        added, removed = steps[step]
        states.append((states[-1] - removed) | added)
    return tuple(states)


def _kinds(text: str, plan: tuple[Operator, ...]) -> tuple[Operator, ...]:
    """The demonstrated kinds: a block in full, or a name alone for the plan's block of that name."""
    by_name = {op.name: op for op in plan}
    kinds: list[Operator] = []
    for block in text.split("\n\n"):
        block = block.strip()
        if block == "None" or not block:
            continue
        if "- Preconditions:" in block:
            kinds.extend(_operators(block))
            continue
        for name in (line.strip() for line in block.splitlines()):
            if name not in by_name:
                raise StandInError(
                    f"the demonstrated kind {name!r} is named alone but the plan holds no action of that name"
                )
            kinds.append(by_name[name])
    return tuple(kinds)


def _embodiment(text: str) -> Embodiment:
    return Embodiment.SUCTION if "VacuumSuction" in _line(text, "The robot's end effector:") else Embodiment.GRIPPER


def _objects(text: str) -> tuple[str, ...]:
    label = "Objects in the scene:" if "Objects in the scene:" in text else "Objects in the deployment scene:"
    return tuple(name.strip() for name in _line(text, label).split(","))


# ---------------------------------------------------------------- answering


def stage_of(system: str) -> str:
    for opening, stage in STAGE_OPENINGS.items():
        if system.startswith(opening):
            return stage
    raise StandInError(
        f"the stand-in model answers NeSyCR's stages only, not a request whose system prompt begins "
        f"{system[:60]!r}; run the baselines with a real model"
    )


def answer(body: Mapping[str, Any]) -> str:
    """The answer text a model would send for one Chat Completions request body."""
    from nesycr.reasoning.offline import OfflineReasoner

    messages = body["messages"]
    stage = stage_of(_message_text(messages[0]))
    user = _message_text(messages[1])  # the request itself; later turns are re-asks of it
    as_json = body.get("response_format", {}).get("type") in {"json_schema", "json_object"}
    reader = _READERS[stage]
    return reader(OfflineReasoner(), user, as_json)


def _label(offline: Any, user: str, as_json: bool) -> str:
    batch = re.search(r"^Label steps (\d+) to (\d+) of the demonstration", user, re.MULTILINE)
    if batch is not None:
        return _label_batch(offline, user, as_json, range(int(batch.group(1)), int(batch.group(2)) + 1))
    before = _state(section(user, "State before the action:"))
    after = _state(section(user, "State after the action:"))
    step = re.search(r"^Step (\d+) of the demonstration", user, re.MULTILINE)
    if step is None:
        raise StandInError("the prompt does not say which step of the demonstration it asks about")
    index = int(step.group(1))
    refused = tuple(Operator(name) for name in re.findall(re.escape(REFUSAL_MARK) + r"(\w+)", user))
    op = offline.label_transition(
        TransitionRequest(
            index,
            _line(user, "Instruction:"),
            _objects(user),
            DEFAULT_PREDICATES,
            before,
            after,
            demonstration=_demonstration(user, index, before),
            refused=refused,
        )
    )
    return json.dumps(_label_fields(op)) if as_json else _label_text(_label_fields(op))


def _label_fields(op: Operator) -> dict[str, Any]:
    return {
        "rationale": f"The atoms that changed show {op.name}.",
        "action": op.name,
        "preconditions": [str(c) for c in op.preconditions],
        "effects": [str(e) for e in op.effects],
    }


def _label_text(fields: Mapping[str, Any]) -> str:
    pre = "\n".join(f"- {c}" for c in fields["preconditions"]) or "- None"
    eff = "\n".join(f"- {e}" for e in fields["effects"])
    return f"Rationale:\n{fields['rationale']}\nAction:\n- {fields['action']}\nPreconditions:\n{pre}\nEffects:\n{eff}\n"


def _label_batch(offline: Any, user: str, as_json: bool, steps: range) -> str:
    """Each asked step labelled on its own, as the one-step request would have it; a step the offline
    reasoner cannot label is answered in words no parser takes, as a model at a loss would."""
    befores = [_state(section(user, f"Step {step}, state before it:")) for step in steps]
    afters = [*befores[1:], _state(section(user, f"State after step {steps[-1]}:"))]
    instruction, objects = _line(user, "Instruction:"), _objects(user)
    labels: list[dict[str, Any]] = []
    for step, before, after in zip(steps, befores, afters, strict=True):
        request = TransitionRequest(
            step,
            instruction,
            objects,
            DEFAULT_PREDICATES,
            before,
            after,
            demonstration=_demonstration(user, step, before),
        )
        try:
            fields = _label_fields(offline.label_transition(request))
        except StandInError:
            raise
        except NesycrError as exc:
            fields = {"rationale": f"I cannot label this step: {exc}", "action": "", "preconditions": [], "effects": []}
        labels.append({"step": step, **fields})
    if as_json:
        return json.dumps({"rationale": "Each step on its own.", "steps": labels})
    return "".join(f"Step {label['step']}:\n" + _label_text(label) for label in labels)


def _observe(offline: Any, user: str, as_json: bool) -> str:
    label = "Atoms reported by the scene's state observer (check them against the images, and complete them):"
    if label not in user:
        raise StandInError(
            "the stand-in model cannot read images: it answers a state translation only from the observer's "
            "atoms in the prompt (reference_states 'show' or 'use')"
        )
    atoms = sorted(_state(section(user, label)))
    if as_json:
        return json.dumps({"rationale": "As observed.", "atoms": [str(a) for a in atoms]})
    return "Rationale:\nThe images agree with the observer.\nState:\n" + "\n".join(f"- {a}" for a in atoms)


def _goal(offline: Any, user: str, as_json: bool) -> str:
    request = GoalRequest(
        instruction=_line(user, "Instruction:"),
        objects=_objects(user),
        predicates=DEFAULT_PREDICATES,
        states=(_state(section(user, "Final demonstrated state:")),),
        operators=_operators(section(user, "Demonstrated actions:")),
        default_goal=_literals(section(user, "Proposed goal:")),
    )
    goal = offline.propose_goal(request)
    if as_json:
        fields = {"rationale": "Checked against the instruction.", "keep_default": goal is None}
        return json.dumps({**fields, "goal": [str(g) for g in goal or ()]})
    listed = "keep" if goal is None else "\n".join(f"- {g}" for g in goal)
    return f"Rationale:\nChecked against the instruction.\nGoal:\n{listed}\n"


def _patch(offline: Any, user: str, as_json: bool) -> str:
    failing_text = section(user, "Action that cannot be executed:")
    initial = section(user, "State of the new setting before the first action:")
    failing_state = section(user, "State when it fails:")
    request = PatchRequest(
        instruction=_line(user, "Instruction:"),
        objects=_objects(user),
        predicates=DEFAULT_PREDICATES,
        embodiment=_embodiment(user),
        executed=_operators(section(user, "Actions already executed:")),
        failing=None if failing_text.startswith("None") else _operators(failing_text)[0],
        remaining=_operators(section(user, "Actions after it:")),
        state=_state(initial if failing_state.startswith(UNCHANGED_STATE) else failing_state),
        violated=_literals(section(user, "Preconditions that do not hold:")),
        goal=_literals(section(user, "Goal:")),
        unmet_goal=_literals(section(user, "Goal literals not yet reached:")),
    )
    request = replace(request, demonstration=_kinds(section(user, KINDS_LABEL), patch_procedure(request)))
    if not initial.startswith("(not given)"):
        request = replace(request, states=rollout(_state(initial), request.executed).states)
    patch = offline.propose_patch(request)
    rationale = patch.rationale or "A missing prerequisite."
    if as_json:
        return json.dumps({"rationale": rationale, "search": patch.search, "replace": patch.replace})
    return f"{rationale}\n\n<<<<<<< SEARCH\n{patch.search}\n=======\n{patch.replace}\n>>>>>>> REPLACE\n"


def _code(offline: Any, user: str, as_json: bool) -> str:
    label = "Each action with its preconditions and effects:"
    request = CodeRequest(
        instruction=_line(user, "Instruction:"),
        objects=_objects(user),
        embodiment=_embodiment(user),
        procedure=_operators(section(user, label)) if label in user else (),
        api_reference=section(user, "Available functions:"),
    )
    try:
        program = offline.write_code(request)
    except OperatorRefused as refusal:
        step = _refused_step(request.procedure, refusal)
        if as_json:
            fields = {"rationale": refusal.reason, "code": "", "cannot_realise": f"{step}: {refusal.reason}"}
            return json.dumps(fields)
        return f"Cannot realise step {step}: {refusal.reason}\n"
    if as_json:
        return json.dumps({"rationale": "It follows the procedure.", "code": program, "cannot_realise": ""})
    return f"Here is the program.\n\n```python\n{program}\n```\n"


def _refused_step(procedure: tuple[Operator, ...], refusal: OperatorRefused) -> int:
    """The number of the refused step: the first of its name with its effects."""
    for number, op in enumerate(procedure, start=1):
        if op.name == refusal.operator and tuple(map(str, op.effects)) == refusal.effects:
            return number
    raise StandInError(f"the offline code writer refused {refusal.operator}, which is not a step of the prompt")


_READERS: Mapping[str, Callable[[Any, str, bool], str]] = {
    "label_transition": _label,
    "translate_observation": _observe,
    "translate_target": _observe,
    "propose_goal": _goal,
    "propose_patch": _patch,
    "write_code": _code,
}


# ---------------------------------------------------------------- what it costs


def estimate_tokens(text: str) -> int:
    """About what a BPE tokenizer gives for English and code: a word per four letters, a token per mark."""
    words = re.findall(r"[A-Za-z]+|\d+|[^\sA-Za-z\d]", text)
    return sum(max(1, math.ceil(len(w) / 4)) if w[0].isalnum() else 1 for w in words)


def image_tokens(png: bytes, detail: str = "high") -> int:
    """An image's tokens from its size (the PNG header's width and height) and its detail."""
    size = png_size(png)
    if size is None or detail == "low":
        return IMAGE_BASE_TOKENS
    fit = min(1.0, 2048 / max(size))
    width, height = float(size[0]) * fit, float(size[1]) * fit
    shrink = min(1.0, 768 / min(width, height))
    tiles = math.ceil(width * shrink / 512) * math.ceil(height * shrink / 512)
    return IMAGE_BASE_TOKENS + IMAGE_TILE_TOKENS * tiles


def request_tokens(body: Mapping[str, Any]) -> int:
    """The estimated input tokens of a request: its messages' text and images, and its schema."""
    total = 0
    for message in body["messages"]:
        total += 4  # the role and the turn's delimiters
        content = message["content"]
        if isinstance(content, str):
            total += estimate_tokens(content)
            continue
        for part in content:
            if part.get("type") == "text":
                total += estimate_tokens(str(part["text"]))
            elif part.get("type") == "image_url":
                url = str(part["image_url"]["url"])
                detail = str(part["image_url"].get("detail", "high"))
                total += image_tokens(base64.b64decode(url.split(",", 1)[1][:64]), detail)
    schema = body.get("response_format", {}).get("json_schema")
    if schema is not None:
        total += estimate_tokens(json.dumps(schema))
    return total


def completion_body(body: Mapping[str, Any]) -> dict[str, Any]:
    """The Chat Completions response the stand-in sends for one request body.

    Where the offline reasoner finds no answer, the stand-in says so in words no parser takes,
    as a model at a loss would; the VLM path re-asks and then fails the stage, as the offline
    reasoner's own failure would.
    """
    try:
        text = answer(body)
    except StandInError:
        raise
    except NesycrError as exc:
        text = f"I cannot answer this: {exc}"
    prompt_tokens, completion_tokens = request_tokens(body), estimate_tokens(text)
    return {
        "id": "chatcmpl-standin",
        "object": "chat.completion",
        "created": 0,
        "model": str(body["model"]),
        "choices": [{"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": "stop"}],
        "usage": {
            "prompt_tokens": prompt_tokens,
            "completion_tokens": completion_tokens,
            "total_tokens": prompt_tokens + completion_tokens,
        },
    }


def http_client() -> Any:
    """An HTTP client whose transport is the stand-in, for the openai SDK's `http_client`.

    The client is of the SDK's own HTTP library (httpx, or httpx2 in later SDKs), found from
    the SDK's default client. A request the stand-in cannot read is answered with HTTP 400
    and the reason, which the VLM path reports as a refused request naming the stage.
    """
    import openai

    library = next(
        sys.modules[cls.__module__.split(".")[0]]
        for cls in openai.DefaultHttpxClient.__mro__
        if cls.__module__.split(".")[0] not in {"openai", "builtins"}
    )
    httpx: Any = library

    def handle(request: Any) -> Any:
        body = json.loads(request.content)
        try:
            return httpx.Response(200, json=completion_body(body))
        except StandInError as exc:
            return httpx.Response(400, json={"error": {"message": str(exc), "type": "invalid_request_error"}})

    return httpx.Client(transport=httpx.MockTransport(handle))
