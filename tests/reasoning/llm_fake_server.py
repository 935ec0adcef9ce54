"""A fake vision-language model behind a real HTTP server on 127.0.0.1 (pytest-httpserver).

`FakeVLM` speaks the OpenAI Chat Completions protocol. It answers from a script when one
is queued (bad answers, faults), and otherwise plays a competent model: the package's
stand-in (`nesycr.reasoning.llm.standin`), which recognises the stage from the system prompt
and answers from the request's own text through the offline reasoner. It never sees the
pipeline's objects, so a test built on it depends on what the prompts carry, not on exact ids.
"""

from __future__ import annotations

import json
import socket
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from pytest_httpserver import HTTPServer
from werkzeug import Request, Response

from nesycr.reasoning.llm import standin

PATH = "/v1/chat/completions"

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
    return standin.stage_of(text_of(body["messages"][0]))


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


def competent_answer(body: dict[str, Any]) -> str:
    """What the package's stand-in model answers: the offline reasoner over what the prompt shows."""
    return standin.answer(body)
