"""`make_llm_reasoner`: the one entry point the registry and the CLI call."""

from __future__ import annotations

from typing import Any

from nesycr.reasoning.llm.reasoner import LLMReasoner
from nesycr.reasoning.llm.settings import LLMSettings


def make_llm_reasoner(**options: Any) -> LLMReasoner:
    """A VLM reasoner from keyword options over environment variables (see `LLMSettings`).

    `make_llm_reasoner(model="gpt-5-mini")` uses OpenAI with OPENAI_API_KEY;
    `make_llm_reasoner(base_url="http://localhost:8000/v1", model="Qwen/Qwen2.5-VL-7B-Instruct")`
    a vLLM server; `make_llm_reasoner(cache_dir="runs/x/llm", cache_mode="replay")` replays a run
    with no server at all. Options set to None are ignored, so CLI flags can be passed through.
    """
    return LLMReasoner(LLMSettings.from_options(**options))
