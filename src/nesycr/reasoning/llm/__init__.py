"""The VLM reasoner: any OpenAI-compatible model, robust parsing, cache and replay.

Use it through the registry (`make_reasoner("llm", **options)`) or `make_llm_reasoner`:

* OpenAI: set `OPENAI_API_KEY`; `model="gpt-5"` (the default) or any other model name.
* vLLM, Ollama, a llama.cpp server: `base_url="http://localhost:8000/v1"` (no key needed)
  and the model name the server serves. A server that refuses JSON-schema output, or a
  parameter such as `reasoning_effort`, is answered in the next weaker form, once per run.
* Reproducible runs: `cache_dir=...` records every answer (keyed by the hash of the whole
  request, images included); `cache_mode="replay"` runs again from that folder with no
  server and no key, and stops with `ReplayMissError` at the first request it lacks.

The same settings can come from the environment: `NESYCR_LLM_MODEL`, `NESYCR_LLM_BASE_URL`
(or `OPENAI_BASE_URL`), `NESYCR_LLM_CACHE_DIR`, `NESYCR_LLM_CACHE_MODE`, and the others in
`settings.ENVIRONMENT`. Prompts are package data, one file per stage, in
`nesycr/reasoning/prompts/`.

Layout: `settings` (the validated settings), `request` (wire format and hash), `client`
(transport, retries), `cache`, `endpoint` (cache + fallbacks), `prompts`, `stages` (prompt
values per stage), `answer_text`, `vocabulary`, `schemas`, `parsing`, `patch_text`
(answers into typed values), `reasoner` (`LLMReasoner`), `factory`.
"""

from nesycr.reasoning.llm.cache import ResponseCache
from nesycr.reasoning.llm.factory import make_llm_reasoner
from nesycr.reasoning.llm.reasoner import CallRecord, LLMReasoner
from nesycr.reasoning.llm.settings import CacheMode, LLMSettings, OutputMode

__all__ = [
    "CacheMode",
    "CallRecord",
    "LLMReasoner",
    "LLMSettings",
    "OutputMode",
    "ResponseCache",
    "make_llm_reasoner",
]
