"""Methods by name, loaded lazily, so a baseline is one more line here."""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from typing import Any

from nesycr.errors import ConfigError
from nesycr.methods.problem import Method

METHODS: Mapping[str, str] = {
    "nesycr": "nesycr.methods.nesycr:NeSyCR",
    "no_adaptation": "nesycr.methods.no_adaptation:NoAdaptation",
    "llm_dm": "nesycr.methods.llm_dm:LLMDM",
    "demo2code": "nesycr.methods.baselines.demo2code:Demo2Code",
    "gpt4v_robotics": "nesycr.methods.baselines.gpt4v_robotics:GPT4VRobotics",
    "critic_v": "nesycr.methods.baselines.critic_v:CriticV",
    "morevqa": "nesycr.methods.baselines.morevqa:MoReVQA",
    "statler": "nesycr.methods.baselines.statler:Statler",
}
"""name -> "module:factory"; each factory takes keyword options (reasoner, budget, ...)."""


def method_names() -> tuple[str, ...]:
    return tuple(METHODS)


def make_method(name: str, **options: Any) -> Method:
    try:
        target = METHODS[name]
    except KeyError:
        raise ConfigError(f"unknown method {name!r}; choose one of: {', '.join(METHODS)}") from None
    module_name, _, attr = target.partition(":")
    factory = getattr(importlib.import_module(module_name), attr)
    method = factory(**options)
    if not isinstance(method, Method):
        raise ConfigError(f"{target} did not build a method (it has no name or specify)")
    return method
