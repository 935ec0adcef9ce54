"""What the reasoner talks to: the cache in front of the server, and the fallbacks it learns.

The endpoint keeps two facts about the server for the rest of the session: the strongest
output format it accepted (JSON schema, then JSON object, then plain text) and the
parameters it refused (a llama.cpp server may refuse `reasoning_effort`). A refusal
re-renders the request in the weaker form and sends it again; the refusal itself is cached
like an answer, so a replayed run takes the same path without a server.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from nesycr.errors import EndpointError
from nesycr.reasoning.llm.cache import ResponseCache
from nesycr.reasoning.llm.client import ChatClient
from nesycr.reasoning.llm.request import ChatReply, ChatRequest, Message, Rejection
from nesycr.reasoning.llm.settings import CacheMode, LLMSettings, OutputMode

Render = Callable[[OutputMode], tuple[Message, ...]]


class Endpoint:
    """Answers rendered requests from the cache or the server, falling back on refusals."""

    def __init__(self, settings: LLMSettings, client: ChatClient | None = None) -> None:
        self.settings = settings
        self.client = client if client is not None else ChatClient(settings)
        mode = settings.effective_cache_mode
        self.cache: ResponseCache | None = None
        if mode is not CacheMode.OFF and settings.cache_dir is not None:
            self.cache = ResponseCache(settings.cache_dir, mode)
        if mode is not CacheMode.REPLAY:
            self.client.check_credentials()
        self.mode = settings.first_output_mode
        self.dropped: set[str] = set()
        self.rejections: list[Rejection] = []

    def params(self, stage: str) -> dict[str, Any]:
        s = self.settings
        wanted: dict[str, Any] = {
            "reasoning_effort": s.effort_for(stage),
            "temperature": s.temperature,
            "max_completion_tokens": s.max_output_tokens,
        }
        return {k: v for k, v in wanted.items() if v is not None and k not in self.dropped}

    def ask(self, stage: str, render: Render, schema: Mapping[str, Any]) -> ChatReply:
        """One answer for the messages `render` builds in the current output mode."""
        for _ in range(len(OutputMode) + 4):
            request = ChatRequest(stage, self.settings.model, render(self.mode), self.mode, schema, self.params(stage))
            outcome = self.cache.lookup(request) if self.cache is not None else None
            if outcome is None:
                outcome = self.client.send(request)
                if self.cache is not None:
                    self.cache.store(request, outcome)
            if isinstance(outcome, ChatReply):
                return outcome
            self._fall_back(outcome, request)
        raise EndpointError(
            f"stage {stage!r}: the server kept refusing the request after every fallback "
            f"(refusals: {'; '.join(r.message for r in self.rejections[-3:])})"
        )

    def _fall_back(self, rejection: Rejection, request: ChatRequest) -> None:
        self.rejections.append(rejection)
        if rejection.kind == "parameter" and rejection.parameter in request.params:
            self.dropped.add(rejection.parameter)
            return
        weaker = request.mode.weaker()
        if rejection.kind == "format" and weaker is not None and self.settings.output_mode == "auto":
            self.mode = weaker
            return
        hint = (
            "set output_mode to 'auto' to let the reasoner fall back"
            if self.settings.output_mode != "auto"
            else "the server takes no weaker form"
        )
        raise EndpointError(
            f"stage {request.stage!r}: the server refused {request.mode.value} output ({rejection.message}); {hint}"
        )
