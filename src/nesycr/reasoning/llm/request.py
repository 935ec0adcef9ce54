"""One chat request as it goes on the wire, its canonical hash, and the answer that came back.

A request is plain JSON (OpenAI Chat Completions messages, images inlined as data URLs),
so its hash covers everything that can change an answer: the model, every message with
every image byte, the output format and the sampling parameters.
"""

from __future__ import annotations

import base64
import copy
import hashlib
import json
import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from nesycr.reasoning.llm.settings import OutputMode
from nesycr.reasoning.protocol import Image

Message = dict[str, Any]

LOW_DETAIL_PIXELS = 512
"""The side of a vision model's low-detail thumbnail: an image no larger loses nothing at low detail."""


def png_size(png: bytes) -> tuple[int, int] | None:
    """(width, height) from a PNG's header; None for bytes that are not a PNG."""
    if png[:8] != b"\x89PNG\r\n\x1a\n" or len(png) < 24:
        return None
    width, height = struct.unpack(">II", png[16:24])
    return int(width), int(height)


def image_detail(png: bytes) -> str:
    """'low' for an image that fits the low-detail thumbnail (a third of the tokens, nothing lost), else 'high'."""
    size = png_size(png)
    return "low" if size is not None and max(size) <= LOW_DETAIL_PIXELS else "high"


def image_data_url(image: Image) -> str:
    """The PNG as a base64 data URL, the form every OpenAI-compatible vision server takes."""
    return "data:image/png;base64," + base64.b64encode(image.png).decode("ascii")


def user_message(text: str, images: Sequence[Image] = ()) -> Message:
    """A user turn: the text, then each image after its caption."""
    if not images:
        return {"role": "user", "content": text}
    parts: list[dict[str, Any]] = [{"type": "text", "text": text}]
    for image in images:
        parts.append({"type": "text", "text": image.caption})
        url = {"url": image_data_url(image), "detail": image_detail(image.png)}
        parts.append({"type": "image_url", "image_url": url})
    return {"role": "user", "content": parts}


def transcript(messages: Sequence[Message]) -> str:
    """The messages as a person reads them: each turn under its role, an image as `[image]` after its caption."""
    turns = []
    for message in messages:
        content = message["content"]
        if isinstance(content, str):
            text = content
        else:
            text = "\n".join(part["text"] if part["type"] == "text" else "[image]" for part in content)
        turns.append(f"[{message['role']}]\n{text}")
    return "\n\n".join(turns)


def text_message(role: str, text: str) -> Message:
    return {"role": role, "content": text}


def response_format(mode: OutputMode, name: str, schema: Mapping[str, Any]) -> dict[str, Any] | None:
    """The `response_format` body field for a mode; None for plain text (the field is left out)."""
    if mode is OutputMode.JSON_SCHEMA:
        return {"type": "json_schema", "json_schema": {"name": name, "strict": True, "schema": dict(schema)}}
    if mode is OutputMode.JSON_OBJECT:
        return {"type": "json_object"}
    return None


@dataclass(frozen=True, eq=False)
class ChatRequest:
    """Everything sent for one answer; `body()` is the JSON the server receives."""

    stage: str
    model: str
    messages: tuple[Message, ...]
    mode: OutputMode
    schema: Mapping[str, Any] = field(default_factory=dict)
    params: Mapping[str, Any] = field(default_factory=dict)
    """Sampling and reasoning parameters (temperature, reasoning_effort, max_completion_tokens)."""

    def body(self) -> dict[str, Any]:
        out: dict[str, Any] = {"model": self.model, "messages": [copy.deepcopy(m) for m in self.messages]}
        fmt = response_format(self.mode, self.stage, self.schema)
        if fmt is not None:
            out["response_format"] = fmt
        out.update(self.params)
        return out

    def key(self) -> str:
        """SHA-256 of the canonical JSON of the body: equal requests, equal keys, on any machine."""
        return hashlib.sha256(canonical_json(self.body()).encode("utf-8")).hexdigest()

    def summary(self) -> dict[str, Any]:
        """The body with every image replaced by the hash of its bytes, to store beside an answer."""
        summary: dict[str, Any] = _without_images(self.body())
        return summary


def canonical_json(value: Any) -> str:
    return json.dumps(value, sort_keys=True, ensure_ascii=False, separators=(",", ":"), allow_nan=False)


def _without_images(value: Any) -> Any:
    if isinstance(value, dict):
        if value.get("type") == "image_url":
            url = value["image_url"]["url"]
            digest = hashlib.sha256(url.encode("ascii")).hexdigest()
            return {"type": "image_url", "image_url": {"url": f"sha256:{digest}"}}
        return {k: _without_images(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_without_images(v) for v in value]
    return value


@dataclass(frozen=True)
class ChatReply:
    """The answer text and what it cost; `cached` replies cost nothing now but report what they cost then."""

    text: str
    input_tokens: int = 0
    output_tokens: int = 0
    seconds: float = 0.0
    finish_reason: str = ""
    retries: int = 0
    cached: bool = False

    def to_json(self) -> dict[str, Any]:
        return {
            "text": self.text,
            "input_tokens": self.input_tokens,
            "output_tokens": self.output_tokens,
            "seconds": self.seconds,
            "finish_reason": self.finish_reason,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ChatReply:
        return cls(
            text=str(data["text"]),
            input_tokens=int(data.get("input_tokens", 0)),
            output_tokens=int(data.get("output_tokens", 0)),
            seconds=float(data.get("seconds", 0.0)),
            finish_reason=str(data.get("finish_reason", "")),
            cached=True,
        )


@dataclass(frozen=True)
class Rejection:
    """A server's lasting refusal of part of a request: the output format, or one parameter.

    It is recorded in the cache like an answer, so a replayed run falls back exactly as the
    recorded one did.
    """

    kind: str
    """'format' or 'parameter'."""
    parameter: str = ""
    message: str = ""

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "parameter": self.parameter, "message": self.message}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Rejection:
        return cls(str(data["kind"]), str(data.get("parameter", "")), str(data.get("message", "")))
