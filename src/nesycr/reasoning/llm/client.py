"""The transport: one request to an OpenAI-compatible server through the `openai` SDK.

The SDK's own retries are switched off so that the policy is ours and visible: a bounded
number of retries after a 429, 408/409, a 5xx, a read timeout, a dropped connection or a
body with no answer, waiting the server's Retry-After when it sends one (capped) and an
exponential backoff when it does not. A 400/422 on part of a request is not retried but
returned as a `Rejection` (the output format, or a parameter the server does not take) so
the caller can fall back. Everything else is an `EndpointError` that says what to check.
"""

from __future__ import annotations

import contextlib
import email.utils
import math
import os
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any

from nesycr.errors import ConfigError, EndpointError, writable
from nesycr.reasoning.llm import standin
from nesycr.reasoning.llm.rate_limit import RateLimit, shared_limit
from nesycr.reasoning.llm.request import ChatReply, ChatRequest, Rejection
from nesycr.reasoning.llm.settings import LLMSettings, OutputMode

FORMAT_WORDS = ("response_format", "json_schema", "json_object", "schema", "json", "structured", "grammar")


DEADLINE_GRACE_S = 0.5
"""Beyond `timeout_s`, the time the SDK gets to report its own read timeout before the deadline cuts in."""


class _DeadlinePassed(Exception):
    """The request ran past its overall deadline."""


@dataclass(frozen=True)
class _Fault:
    """A failure worth retrying, with the wait the server asked for."""

    description: str
    retry_after: float | None = None
    slows_everyone: bool = False
    """A 429: the server is over its limit for the whole run, so the back-off is shared."""


class ChatClient:
    """Sends `ChatRequest`s; built lazily, so a replayed run needs no key and no server."""

    def __init__(
        self,
        settings: LLMSettings,
        *,
        environ: Mapping[str, str] | None = None,
        sleep: Callable[[float], None] = time.sleep,
        clock: Callable[[], float] = time.monotonic,
        limit: RateLimit | None = None,
    ) -> None:
        self.settings = settings
        self._environ = os.environ if environ is None else environ
        self._sleep = sleep
        self._clock = clock
        self._sdk: Any = None
        if limit is None:
            limit = shared_limit(settings.base_url or "openai", settings.rate_file, settings.max_rpm, settings.max_tpm)
        self._limit = limit

    def check_credentials(self) -> None:
        """Fail now, not at the first call, when there is no key for a server that needs one."""
        self.settings.resolve_api_key(self._environ)

    def _client(self) -> Any:
        if self._sdk is None:
            self._sdk = _shared_sdk(self.settings, self.settings.resolve_api_key(self._environ))
        return self._sdk

    def send(self, request: ChatRequest) -> ChatReply | Rejection:
        """The answer, or the server's refusal of part of the request; `EndpointError` otherwise."""
        start = self._clock()
        faults: list[str] = []
        for attempt in range(self.settings.max_retries + 1):
            self._limit.wait_turn(self._sleep)
            outcome = self._attempt(self._client(), request)
            if not isinstance(outcome, _Fault):
                if isinstance(outcome, ChatReply):
                    self._limit.spent(outcome.input_tokens + outcome.output_tokens)
                    return ChatReply(
                        text=outcome.text,
                        input_tokens=outcome.input_tokens,
                        output_tokens=outcome.output_tokens,
                        seconds=self._clock() - start,
                        finish_reason=outcome.finish_reason,
                        retries=attempt,
                    )
                return outcome
            faults.append(outcome.description)
            if attempt < self.settings.max_retries:
                delay = self._delay(attempt, outcome.retry_after)
                if outcome.slows_everyone:
                    self._limit.hold(delay)  # every caller of the run waits it out, this one at its next turn
                else:
                    self._sleep(delay)
        where = self.settings.base_url or "the OpenAI API"
        raise EndpointError(
            f"stage {request.stage!r}: {where} failed {len(faults)} time(s) for model {request.model!r}; "
            f"last: {faults[-1]}. Check that the server is up and not overloaded, or raise max_retries / "
            "timeout_s."
        )

    def _delay(self, attempt: int, retry_after: float | None) -> float:
        s = self.settings
        if retry_after is not None:
            return min(retry_after, s.retry_after_max_s)
        return float(min(s.backoff_max_s, s.backoff_s * (2**attempt)))

    def _attempt(self, client: Any, request: ChatRequest) -> ChatReply | Rejection | _Fault:
        import openai

        try:
            completion = self._within_deadline(client, request)
        except _DeadlinePassed:
            return _Fault(
                f"no complete answer within the deadline of {self.settings.timeout_s:g} s (the server sent "
                "nothing, or its body too slowly)"
            )
        except openai.APITimeoutError:
            return _Fault(f"no answer within the read timeout of {self.settings.timeout_s:g} s")
        except openai.APIConnectionError as exc:
            return _Fault(f"connection failed or dropped ({_cause(exc)})")
        except openai.APIStatusError as exc:
            return self._status(exc, request)
        except ValueError as exc:  # UnicodeDecodeError and JSONDecodeError among them
            return _Fault(f"the server's body could not be read as JSON text ({writable(str(exc))})")
        return _reply(completion)

    def _within_deadline(self, client: Any, request: ChatRequest) -> Any:
        """The SDK's call, cut off at `timeout_s` in all: its read timeout restarts with every chunk.

        The call runs on a helper thread; past the deadline the SDK client is closed, which ends
        the helper's read, and a fresh client is built for the next request.
        """
        box: dict[str, Any] = {}

        def call() -> None:
            try:
                box["value"] = client.chat.completions.create(**request.body())
            except BaseException as exc:  # handed to the caller's thread as it is
                box["error"] = exc

        helper = threading.Thread(target=call, name="nesycr-llm-request", daemon=True)
        helper.start()
        helper.join(self.settings.timeout_s + DEADLINE_GRACE_S)
        if helper.is_alive():
            self._sdk = None
            _forget_sdk(client)
            with contextlib.suppress(Exception):  # the deadline's verdict stands whatever closing says
                client.close()  # other callers reading through it see a dropped connection, and retry
            raise _DeadlinePassed
        if "error" in box:
            raise box["error"]
        return box["value"]

    def _status(self, exc: Any, request: ChatRequest) -> Rejection | _Fault:
        status = int(exc.status_code)
        detail = _detail(exc)
        if status in (408, 409, 429) or status >= 500:
            return _Fault(f"HTTP {status}: {detail}", _retry_after(exc.response.headers), status == 429)
        if status in (400, 422):
            lowered = detail.lower()
            for name in request.params:
                if name in lowered:
                    return Rejection("parameter", name, f"HTTP {status}: {detail}")
            if request.mode is not OutputMode.TEXT:
                return Rejection("format", "", f"HTTP {status}: {detail}")
            raise EndpointError(
                f"stage {request.stage!r}: the server refused the request (HTTP {status}: {detail}); "
                "check the model name, the prompt length and the parameters"
            )
        if status in (401, 403):
            raise EndpointError(
                f"the server refused the API key (HTTP {status}: {detail}): set {self.settings.api_key_env} "
                "to a valid key"
            )
        if status == 404:
            raise EndpointError(
                f"not found (HTTP 404: {detail}): check the model name {request.model!r} and the base URL "
                f"{self.settings.base_url!r} (an OpenAI-compatible base URL usually ends in /v1)"
            )
        raise EndpointError(f"stage {request.stage!r}: unexpected HTTP {status} from the server: {detail}")


_SDK_CLIENTS: dict[tuple[str, str | None, float, float], Any] = {}
_SDK_LOCK = threading.Lock()


def _shared_sdk(settings: LLMSettings, api_key: str) -> Any:
    """One SDK client per endpoint and key in the process, shared by every caller's thread.

    Building one costs about 0.1 s of CPU, which a run of hundreds of episodes in flight
    (`--concurrency`) would pay per episode; the client and its connection pool are thread-safe.
    """
    try:
        import openai
    except ImportError:
        raise ConfigError("the VLM reasoner needs the openai package: pip install 'nesycr[llm]'") from None
    key = (api_key, settings.base_url, settings.timeout_s, settings.connect_timeout_s)
    timeout = openai.Timeout(settings.timeout_s, connect=settings.connect_timeout_s)
    with _SDK_LOCK:
        if key not in _SDK_CLIENTS:
            if settings.is_standin:
                _SDK_CLIENTS[key] = openai.OpenAI(
                    api_key=api_key,
                    base_url=standin.STANDIN_URL,
                    timeout=timeout,
                    max_retries=0,
                    http_client=standin.http_client(),
                )
            else:
                _SDK_CLIENTS[key] = openai.OpenAI(
                    api_key=api_key, base_url=settings.base_url, timeout=timeout, max_retries=0
                )
        return _SDK_CLIENTS[key]


def _forget_sdk(client: Any) -> None:
    """Build a fresh client next time: this one is being closed to end a read past its deadline."""
    with _SDK_LOCK:
        for key, value in list(_SDK_CLIENTS.items()):
            if value is client:
                del _SDK_CLIENTS[key]


def _reply(completion: Any) -> ChatReply | _Fault:
    choices = getattr(completion, "choices", None)
    if not isinstance(choices, list) or not choices:
        return _Fault(f"the server's body held no answer (choices is {type(choices).__name__}, not a non-empty list)")
    message = getattr(choices[0], "message", None)
    if message is None:
        return _Fault("the server's first choice holds no message")
    text = _content_text(getattr(message, "content", None))
    if not text and getattr(message, "refusal", None):
        text = str(message.refusal)
    usage = getattr(completion, "usage", None)
    return ChatReply(
        text=writable(text),
        input_tokens=_tokens(getattr(usage, "prompt_tokens", 0)),
        output_tokens=_tokens(getattr(usage, "completion_tokens", 0)),
        finish_reason=writable(str(getattr(choices[0], "finish_reason", "") or "")),
    )


def _tokens(value: Any) -> int:
    """A token count from the server's usage; anything but a non-negative integer counts as unknown (0)."""
    return value if isinstance(value, int) and not isinstance(value, bool) and value >= 0 else 0


def _content_text(content: Any) -> str:
    """The answer text, also when a server sends content as a list of parts."""
    if content is None:
        return ""
    if isinstance(content, str):
        return content
    if isinstance(content, list):
        parts = [p.get("text", "") if isinstance(p, dict) else getattr(p, "text", "") for p in content]
        return "".join(str(p) for p in parts if p)
    return str(content)


def _detail(exc: Any) -> str:
    body = getattr(exc, "body", None)
    if isinstance(body, dict):
        error = body.get("error", body)
        if isinstance(error, dict) and error.get("message"):
            return str(error["message"])[:500]
        return str(error)[:500]
    return str(getattr(exc, "message", exc))[:500]


def _cause(exc: BaseException) -> str:
    inner = exc.__cause__ or exc.__context__
    return f"{type(inner).__name__}: {inner}" if inner is not None else str(exc)


def _seconds(raw: str | None, scale: float = 1.0) -> float | None:
    """A non-negative finite number of seconds, or None when the header is absent or not a number."""
    if not raw:
        return None
    try:
        value = float(raw) / scale
    except ValueError:
        return None
    return value if math.isfinite(value) and value >= 0 else None


def _retry_after(headers: Mapping[str, str]) -> float | None:
    """Seconds from `retry-after-ms`, or `retry-after` as seconds or an HTTP date; None if absent."""
    value = _seconds(headers.get("retry-after-ms"), 1000.0)
    if value is None:
        value = _seconds(headers.get("retry-after"))
    if value is not None:
        return value
    raw = headers.get("retry-after")
    if not raw:
        return None
    try:
        when = email.utils.parsedate_to_datetime(raw)
    except (TypeError, ValueError):
        return None
    if when.tzinfo is None:
        when = when.replace(tzinfo=UTC)
    return max(0.0, (when - datetime.now(UTC)).total_seconds())
