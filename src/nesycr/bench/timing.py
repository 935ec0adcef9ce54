"""Where an episode's time goes: the reasoner, the symbolic tool, the simulator (Table 13's split)."""

from __future__ import annotations

import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any

from nesycr.errors import ConfigError
from nesycr.reasoning.protocol import DomainModeller, Question, Questioner, Reasoner, StageUsage


class Stopwatch:
    """Named wall-clock accumulators."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}

    @contextmanager
    def measure(self, name: str) -> Iterator[None]:
        started = time.perf_counter()
        try:
            yield
        finally:
            self.add(name, time.perf_counter() - started)

    def add(self, name: str, seconds: float) -> None:
        self.seconds[name] = self.seconds.get(name, 0.0) + seconds


class TimedReasoner:
    """A reasoner wrapper that measures the wall time of every stage call.

    The pipeline's time outside these calls, inside a method, is the symbolic tool's
    (rollouts, verification, patch application), so the split needs no cooperation from
    the reasoner or the method.
    """

    def __init__(self, inner: Reasoner, stopwatch: Stopwatch) -> None:
        self._inner = inner
        self._stopwatch = stopwatch
        self.name = inner.name
        self.reads_images = inner.reads_images
        self.answers_questions = isinstance(inner, Questioner)

    def _timed(self, stage: str, request: Any) -> Any:
        with self._stopwatch.measure("reasoner"):
            return getattr(self._inner, stage)(request)

    def label_transition(self, request: Any) -> Any:
        return self._timed("label_transition", request)

    def translate_observation(self, request: Any) -> Any:
        return self._timed("translate_observation", request)

    def propose_goal(self, request: Any) -> Any:
        return self._timed("propose_goal", request)

    def propose_patch(self, request: Any) -> Any:
        return self._timed("propose_patch", request)

    def write_code(self, request: Any) -> Any:
        return self._timed("write_code", request)

    def propose_domain(self, request: Any) -> Any:
        if not isinstance(self._inner, DomainModeller):
            raise ConfigError(
                f"the {self._inner.name!r} reasoner does not propose planning domains, which llm_dm needs; "
                "run llm_dm with --reasoner offline"
            )
        return self._timed("propose_domain", request)

    def ask(self, question: Question, read: Any) -> Any:
        if not isinstance(self._inner, Questioner):
            raise ConfigError(
                f"the {self._inner.name!r} reasoner does not answer free-form questions, which the VLM "
                "baselines ask; run them with --reasoner llm"
            )
        with self._stopwatch.measure("reasoner"):
            return self._inner.ask(question, read)

    def usage(self) -> Mapping[str, StageUsage]:
        return self._inner.usage()

    def records(self) -> tuple[Any, ...]:
        """The inner reasoner's record of each call with its prompt and answer; () for one that keeps none."""
        records = getattr(self._inner, "records", None)
        return tuple(records()) if callable(records) else ()
