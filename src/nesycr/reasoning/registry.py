"""Reasoners by name, loaded lazily so that the offline default never imports an LLM client."""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from typing import Any

from nesycr.errors import ReasonerError
from nesycr.reasoning.protocol import Reasoner

REASONERS: Mapping[str, tuple[str, str | None]] = {
    "offline": ("nesycr.reasoning.offline:OfflineReasoner", None),
    "llm": ("nesycr.reasoning.llm:make_llm_reasoner", "llm"),
}
"""name -> ("module:factory", the pip extra it needs)."""


def make_reasoner(name: str, **options: Any) -> Reasoner:
    try:
        target, extra = REASONERS[name]
    except KeyError:
        raise ReasonerError(f"unknown reasoner {name!r}; choose one of: {', '.join(REASONERS)}") from None
    module_name, _, attr = target.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        hint = f" (install it with: pip install 'nesycr[{extra}]')" if extra else ""
        raise ReasonerError(f"reasoner {name!r} needs the module {exc.name!r}{hint}") from exc
    factory = getattr(module, attr)
    reasoner: Reasoner = factory(**options)
    return reasoner
