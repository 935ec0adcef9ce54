"""Settings of the VLM reasoner: one validated value, from options and the environment.

Options given explicitly win over environment variables, which win over the defaults. The
defaults follow the reference implementation (GPT-5, reasoning effort "low", "medium" for
code) but every value can be changed, so that any OpenAI-compatible server works: set
`base_url` for vLLM, Ollama or a llama.cpp server, where no API key is needed.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from enum import StrEnum
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, SecretStr, ValidationError, model_validator

from nesycr.errors import ConfigError

STANDIN_MODEL = "standin"
"""The model name that selects the in-process stand-in (`nesycr.reasoning.llm.standin`)."""


class CacheMode(StrEnum):
    """`off`: no cache; `read-write`: answer from the cache, record what is new; `replay`: cache only."""

    OFF = "off"
    READ_WRITE = "read-write"
    REPLAY = "replay"


class OutputMode(StrEnum):
    """How structured an answer the server is asked for, strongest first."""

    JSON_SCHEMA = "json_schema"
    JSON_OBJECT = "json_object"
    TEXT = "text"

    def weaker(self) -> OutputMode | None:
        order = list(OutputMode)
        index = order.index(self)
        return order[index + 1] if index + 1 < len(order) else None


ReferenceStates = Literal["use", "show", "ignore"]

ENVIRONMENT: Mapping[str, str] = {
    "model": "NESYCR_LLM_MODEL",
    "base_url": "NESYCR_LLM_BASE_URL",
    "timeout_s": "NESYCR_LLM_TIMEOUT",
    "max_retries": "NESYCR_LLM_MAX_RETRIES",
    "reasoning_effort": "NESYCR_LLM_REASONING_EFFORT",
    "temperature": "NESYCR_LLM_TEMPERATURE",
    "output_mode": "NESYCR_LLM_OUTPUT_MODE",
    "cache_dir": "NESYCR_LLM_CACHE_DIR",
    "cache_mode": "NESYCR_LLM_CACHE_MODE",
    "reference_states": "NESYCR_LLM_REFERENCE_STATES",
    "max_rpm": "NESYCR_LLM_MAX_RPM",
    "max_tpm": "NESYCR_LLM_MAX_TPM",
    "rate_file": "NESYCR_LLM_RATE_FILE",
    "images": "NESYCR_LLM_IMAGES",
    "label_batch": "NESYCR_LLM_LABEL_BATCH",
}
"""Environment variable for each setting; `OPENAI_BASE_URL` is read too when no base URL is set."""


class LLMSettings(BaseModel):
    """Everything the VLM reasoner needs to reach a model and to record what it said."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    model: str = Field("gpt-5", min_length=1)
    base_url: str | None = None
    """An OpenAI-compatible endpoint such as http://localhost:8000/v1; None means OpenAI itself."""
    api_key: SecretStr | None = None
    api_key_env: str = "OPENAI_API_KEY"
    timeout_s: float = Field(180.0, gt=0)
    """How long one request may take in all, its answer's last byte included (a reasoning model
    may think for minutes); a server that trickles its body is cut off at this deadline too."""
    connect_timeout_s: float = Field(10.0, gt=0)
    max_retries: int = Field(4, ge=0, le=20)
    """Retries of one request after a 429, a 5xx, a timeout or a dropped connection."""
    backoff_s: float = Field(1.0, ge=0)
    backoff_max_s: float = Field(30.0, ge=0)
    retry_after_max_s: float = Field(120.0, ge=0)
    """The longest Retry-After the client waits; a longer one is waited for this long."""
    reasoning_effort: str | None = "low"
    code_reasoning_effort: str | None = "medium"
    temperature: float | None = Field(None, ge=0, le=2)
    max_output_tokens: int | None = Field(None, gt=0)
    output_mode: Literal["auto", "json_schema", "json_object", "text"] = "auto"
    """`auto` starts with JSON schema and falls back when the server rejects it."""
    max_reasks: int = Field(2, ge=0, le=10)
    """Re-asks per stage call after an answer that does not parse or does not validate."""
    images: bool = True
    """Send the rendered views; switch off for a text-only model."""
    reference_states: ReferenceStates = "use"
    """With a privileged observer state: `use` it without a call (as the paper's benchmark does),
    `show` it to the model as observed facts, or `ignore` it (the model reads the images only)."""
    label_context: bool = True
    """When labelling one step, also show what the steps around it changed (one line each); off
    gives the paper's inputs only (the two states, their difference, the views)."""
    label_window: int = Field(0, ge=0)
    """How many steps before and after the labelled one that context shows; 0 shows every step.
    Every step in every request makes labelling cost grow with the square of the demonstration;
    a window of 8 cut the label stage's input tokens by 30%, but the stand-in then lost one of
    30 scenarios (BENCHMARKS.md), so the whole demonstration stays the default."""
    label_batch: int = Field(8, ge=1)
    """Consecutive steps labelled in one request: the instructions, predicates and demonstration
    are sent once for all of them. 1 asks one step a request, as the paper does; a re-ask with
    the symbolic check's verdict is always one step's."""
    max_answer_chars: int = Field(200_000, gt=0)
    max_rpm: float | None = Field(None, gt=0)
    """Requests per minute the whole run may send (every thread and process sharing `rate_file`)."""
    max_tpm: float | None = Field(None, gt=0)
    """Tokens (input and output) per minute the whole run may spend."""
    rate_file: Path | None = None
    """The state file the run's callers share the budget and a 429's back-off through; None: this process."""
    cache_dir: Path | None = None
    cache_mode: CacheMode | None = None
    """None means `read-write` when a cache folder is given, else `off`."""

    @model_validator(mode="after")
    def _cache_needs_folder(self) -> LLMSettings:
        if self.cache_mode in (CacheMode.READ_WRITE, CacheMode.REPLAY) and self.cache_dir is None:
            raise ValueError(f"cache mode {self.cache_mode.value!r} needs a cache folder: set cache_dir")
        return self

    @model_validator(mode="after")
    def _standin_is_local(self) -> LLMSettings:
        if self.is_standin and self.base_url is not None:
            raise ValueError(
                f"model {STANDIN_MODEL!r} is the in-process stand-in and takes no base URL (got {self.base_url!r}); "
                "drop the base URL, or name the model the server serves"
            )
        return self

    @property
    def is_standin(self) -> bool:
        """Whether the model is the stand-in: the offline reasoner answering in a model's words."""
        return self.model == STANDIN_MODEL

    @property
    def effective_cache_mode(self) -> CacheMode:
        if self.cache_mode is not None:
            return self.cache_mode
        return CacheMode.READ_WRITE if self.cache_dir is not None else CacheMode.OFF

    @property
    def first_output_mode(self) -> OutputMode:
        return OutputMode.JSON_SCHEMA if self.output_mode == "auto" else OutputMode(self.output_mode)

    def effort_for(self, stage: str) -> str | None:
        effort = self.code_reasoning_effort if stage == "write_code" else self.reasoning_effort
        return effort or None

    def resolve_api_key(self, environ: Mapping[str, str]) -> str:
        """The key to send; a local server (base_url set) needs none, OpenAI itself does."""
        if self.api_key is not None:
            return self.api_key.get_secret_value()
        if self.is_standin:
            return "standin"
        key = environ.get(self.api_key_env, "")
        if key:
            return key
        if self.base_url is not None:
            return "no-key"
        raise ConfigError(
            f"no API key: set {self.api_key_env} for OpenAI, or give a base URL (--base-url) "
            "for a local OpenAI-compatible server, or replay a recorded run (cache mode 'replay')"
        )

    @classmethod
    def from_options(cls, environ: Mapping[str, str] | None = None, **options: Any) -> LLMSettings:
        """Settings from keyword options over environment variables; options set to None are skipped."""
        env = os.environ if environ is None else environ
        values: dict[str, Any] = {}
        for name, variable in ENVIRONMENT.items():
            if env.get(variable):
                values[name] = env[variable]
        if "base_url" not in values and env.get("OPENAI_BASE_URL"):
            values["base_url"] = env["OPENAI_BASE_URL"]
        values.update({k: v for k, v in options.items() if v is not None})
        try:
            return cls(**values)
        except ValidationError as exc:
            problems = "; ".join(f"{'.'.join(map(str, e['loc'])) or 'settings'}: {e['msg']}" for e in exc.errors())
            raise ConfigError(f"invalid LLM reasoner settings: {problems}") from None
