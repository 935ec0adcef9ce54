"""A fake vision-language model behind a real HTTP server on 127.0.0.1 (pytest-httpserver).

`FakeVLM` speaks the OpenAI Chat Completions protocol. It answers from a script when one
is queued (bad answers, faults), and otherwise plays a competent model: it recognises the
stage from the system prompt and answers from the request's own content, delegating the
reasoning to the offline reasoner over what the prompt shows. It never sees the pipeline's
objects, so a test built on it depends on what the prompts carry, not on exact ids.
"""

from __future__ import annotations

import json
import re
import socket
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

from pytest_httpserver import HTTPServer
from werkzeug import Request, Response

from nesycr.embodiment import Embodiment
from nesycr.symbolic.execution import rollout
from nesycr.symbolic.predicates import DEFAULT_PREDICATES
from nesycr.symbolic.text import parse_literal, parse_operators, parse_state

PATH = "/v1/chat/completions"
STAGE_OPENINGS = {
    "You label robot actions": "label_transition",
    "You turn what a robot's cameras see": "translate_observation",
    "You prepare the counterfactual initial state": "translate_target",
    "You state the goal": "propose_goal",
    "You repair a robot's action plan": "propose_patch",
    "You write Python programs": "write_code",
}

Handler = Callable[[dict[str, Any], Request], Response]


def completion(
    text: str,
    model: str = "fake-vlm",
    *,
    prompt_tokens: int = 100,
    completion_tokens: int = 20,
    finish_reason: str = "stop",
) -> Response:
    body = {
        "id": "chatcmpl-fake",
        "object": "chat.completion",
        "created": 0,
        "model": model,
        "choices": [{"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": finish_reason}],
        "usage": {
            "prompt_tokens": prompt_tokens,
            "completion_tokens": completion_tokens,
            "total_tokens": prompt_tokens + completion_tokens,
        },
    }
    return Response(json.dumps(body), status=200, content_type="application/json")


def error(status: int, message: str, headers: dict[str, str] | None = None) -> Response:
    body = {"error": {"message": message, "type": "invalid_request_error", "code": None}}
    return Response(json.dumps(body), status=status, content_type="application/json", headers=headers or {})


def drop(_: dict[str, Any], request: Request) -> Response:
    """Close the connection without an answer."""
    sock = request.environ["werkzeug.socket"]
    sock.shutdown(socket.SHUT_RDWR)
    sock.close()
    return Response("", status=500)


def stall(seconds: float) -> Handler:
    def handler(body: dict[str, Any], request: Request) -> Response:
        time.sleep(seconds)
        return completion("late")

    return handler


def text_of(message: dict[str, Any]) -> str:
    content = message["content"]
    if isinstance(content, str):
        return content
    return "\n".join(part["text"] for part in content if part["type"] == "text")


def stage_of(body: dict[str, Any]) -> str:
    system = text_of(body["messages"][0])
    for opening, stage in STAGE_OPENINGS.items():
        if system.startswith(opening):
            return stage
    raise AssertionError(f"the fake VLM does not know this system prompt: {system[:80]!r}")


@dataclass
class FakeVLM:
    """Scripted answers first, then competent ones; records every request body."""

    script: deque[str | Handler] = field(default_factory=deque)
    reject_modes: set[str] = field(default_factory=set)
    reject_params: set[str] = field(default_factory=set)
    bodies: list[dict[str, Any]] = field(default_factory=list)

    def install(self, server: HTTPServer) -> FakeVLM:
        server.expect_request(PATH, method="POST").respond_with_handler(self.handle)
        return self

    def queue(self, *items: str | Handler) -> FakeVLM:
        self.script.extend(items)
        return self

    def handle(self, request: Request) -> Response:
        body = json.loads(request.data)
        self.bodies.append(body)
        mode = body.get("response_format", {}).get("type", "text")
        if mode in self.reject_modes:
            return error(400, f"response_format of type '{mode}' is not supported by this server")
        for name in self.reject_params:
            if name in body:
                return error(400, f"Unrecognized request argument supplied: {name}")
        if self.script:
            item = self.script.popleft()
            return completion(item, body["model"]) if isinstance(item, str) else item(body, request)
        return completion(competent_answer(body), body["model"])


# ---------------------------------------------------------------- a competent model


def _block(text: str, label: str) -> str:
    """The text after a 'label:' line, up to a blank line before the next label or the question.

    Labels and questions end in ':', '?' or '.'; operator names and literal lines never do.
    """
    start = text.index(label + "\n") + len(label) + 1
    rest = text[start:]
    match = re.search(r"\n\n(?=[^\n]*[:?.](\n|$))", rest)
    return (rest[: match.start()] if match else rest).strip()


def _line(text: str, label: str) -> str:
    match = re.search(rf"^{re.escape(label)} (.*)$", text, re.MULTILINE)
    assert match, f"no {label!r} line in the prompt"
    return match.group(1).strip()


def _state(text: str) -> frozenset[Any]:
    return frozenset() if text == "None" else parse_state(text)


def _literals(text: str) -> tuple[Any, ...]:
    if text == "None":
        return ()
    return tuple(parse_literal(line[2:]) for line in text.splitlines() if line.startswith("- "))


def _operators(text: str) -> tuple[Any, ...]:
    return () if text.startswith("None") else parse_operators(text)


def _changes(line: str) -> tuple[frozenset[Any], frozenset[Any]]:
    added: set[Any] = set()
    removed: set[Any] = set()
    for part in line.split("; "):
        if part.startswith("(+) "):
            added.add(parse_literal(part[4:]).atom)
        elif part.startswith("(-) "):
            removed.add(parse_literal(part[4:]).atom)
    return frozenset(added), frozenset(removed)


def _demonstration(user: str, index: int, before: frozenset[Any]) -> tuple[frozenset[Any], ...]:
    """Every state of the demonstration, rebuilt from this step's state and each step's changes."""
    label = "What each step of the whole demonstration changed, for context:"
    if label not in user:
        return ()
    steps = [_changes(line.split(": ", 1)[1]) for line in _block(user, label).splitlines()]
    states = [before]
    for added, removed in reversed(steps[: index - 1]):
        states.insert(0, (states[0] - added) | removed)
    for added, removed in steps[index - 1 :]:
        states.append((states[-1] - removed) | added)
    return tuple(states)


def _embodiment(text: str) -> Embodiment:
    return Embodiment.SUCTION if "VacuumSuction" in text else Embodiment.GRIPPER


def competent_answer(body: dict[str, Any]) -> str:
    from nesycr.reasoning.offline import OfflineReasoner
    from nesycr.reasoning.protocol import CodeRequest, PatchRequest, TransitionRequest

    stage = stage_of(body)
    user = text_of(body["messages"][1])
    as_json = body.get("response_format", {}).get("type") in {"json_schema", "json_object"}
    offline = OfflineReasoner()
    objects = (
        tuple(o.strip() for o in _line(user, "Objects in the scene:").split(","))
        if ("Objects in the scene:" in user)
        else tuple(o.strip() for o in _line(user, "Objects in the deployment scene:").split(","))
    )
    instruction = _line(user, "Instruction:")
    if stage == "label_transition":
        before = _state(_block(user, "State before the action:"))
        after = _state(_block(user, "State after the action:"))
        step = re.search(r"Step (\d+) of the demonstration", user)
        assert step is not None, "no step number in the prompt"
        index = int(step.group(1))
        demonstration = _demonstration(user, index, before)
        op = offline.label_transition(
            TransitionRequest(
                index, instruction, objects, DEFAULT_PREDICATES, before, after, demonstration=demonstration
            )
        )
        if as_json:
            return json.dumps(
                {
                    "rationale": f"The state difference shows {op.name}.",
                    "action": op.name,
                    "preconditions": [str(c) for c in op.preconditions],
                    "effects": [str(e) for e in op.effects],
                }
            )
        pre = "\n".join(f"- {c}" for c in op.preconditions) or "- None"
        eff = "\n".join(f"- {e}" for e in op.effects)
        return (
            f"Rationale:\nThe atoms that changed show {op.name}.\nAction:\n- {op.name}\nPreconditions:\n{pre}\n"
            f"Effects:\n{eff}\n"
        )
    if stage in {"translate_observation", "translate_target"}:
        marker = "Atoms reported by the scene's state observer (check them against the images, and complete them):"
        state = _state(_block(user, marker))
        if as_json:
            return json.dumps({"rationale": "As observed.", "atoms": [str(a) for a in sorted(state)]})
        return "Rationale:\nThe images agree with the observer.\nState:\n" + "\n".join(f"- {a}" for a in sorted(state))
    if stage == "propose_goal":
        if as_json:
            return json.dumps({"rationale": "It matches.", "keep_default": True, "goal": []})
        return "Rationale:\nThe proposed goal matches the instruction.\nGoal:\nkeep"
    if stage == "propose_patch":
        failing_text = _block(user, "Action that cannot be executed:")
        failing = None if failing_text.startswith("None") else parse_operators(failing_text)[0]
        request = PatchRequest(
            instruction=instruction,
            objects=objects,
            predicates=DEFAULT_PREDICATES,
            embodiment=_embodiment(_line(user, "The robot's end effector:")),
            executed=_operators(_block(user, "Actions already executed:")),
            failing=failing,
            remaining=_operators(_block(user, "Actions after it:")),
            state=_state(_block(user, "State when it fails:")),
            violated=_literals(_block(user, "Preconditions that do not hold:")),
            goal=_literals(_block(user, "Goal:")),
            unmet_goal=_literals(_block(user, "Goal literals not yet reached:")),
            demonstration=_operators(_block(user, "Kinds of action in the demonstration:")),
        )
        initial = _block(user, "State of the new setting before the first action:")
        if not initial.startswith("(not given)"):
            states = rollout(_state(initial), request.executed).states
            request = replace(request, states=states)
        patch = offline.propose_patch(request)
        if as_json:
            return json.dumps({"rationale": patch.rationale, "search": patch.search, "replace": patch.replace})
        return (
            f"{patch.rationale or 'A missing prerequisite.'}\n\n<<<<<<< SEARCH\n{patch.search}\n=======\n"
            f"{patch.replace}\n>>>>>>> REPLACE\n"
        )
    if stage == "write_code":
        procedure_text = (
            _block(user, "Each action with its preconditions and effects:")
            if ("Each action with its preconditions and effects:" in user)
            else "None"
        )
        request = CodeRequest(
            instruction=instruction,
            objects=objects,
            embodiment=_embodiment(_line(user, "The robot's end effector:")),
            procedure=_operators(procedure_text),
            api_reference=_block(user, "Available functions:"),
        )
        program = offline.write_code(request)
        if as_json:
            return json.dumps({"rationale": "Follows the procedure.", "code": program})
        return f"Here is the program.\n\n```python\n{program}\n```\n"
    raise AssertionError(stage)
