"""The VLM reasoner: any OpenAI-compatible model, robust parsing, cache and replay."""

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
