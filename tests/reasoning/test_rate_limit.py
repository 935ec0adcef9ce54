"""The run-wide request budget: requests and tokens per minute, and a 429's back-off, shared through one file."""

from __future__ import annotations

import itertools
import multiprocessing
import threading
import time
from pathlib import Path

import pytest

from nesycr.errors import ConfigError
from nesycr.reasoning.llm.rate_limit import RateLimit
from nesycr.reasoning.llm.settings import LLMSettings
from tests.reasoning.llm_fake_server import FakeVLM, completion, error
from tests.reasoning.llm_testkit import GOOD, running_server, settings_for, transition_request


class Clock:
    """A clock that moves only when someone sleeps on it."""

    def __init__(self) -> None:
        self.now = 1000.0
        self.sleeps: list[float] = []

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.sleeps.append(seconds)
        self.now += seconds


def test_requests_per_minute_are_spaced_so_no_minute_holds_more() -> None:
    clock = Clock()
    limit = RateLimit(None, max_rpm=30, clock=clock, sleep=clock.sleep)
    starts = []
    for _ in range(10):
        limit.wait_turn()
        starts.append(clock.now)
    assert [round(b - a, 6) for a, b in itertools.pairwise(starts)] == [2.0] * 9
    assert all(sum(1 for t in starts if s <= t < s + 60) <= 30 for s in starts)


def test_a_429_on_one_caller_holds_every_caller_sharing_the_file(tmp_path: Path) -> None:
    clock = Clock()
    first = RateLimit(tmp_path / "rate", clock=clock, sleep=clock.sleep)
    second = RateLimit(tmp_path / "rate", clock=clock, sleep=clock.sleep)
    first.hold(7.5)
    assert second.wait_turn() == 7.5
    assert first.wait_turn() == 0.0, "the hold is over for everyone once waited out"


def test_tokens_per_minute_make_the_next_request_wait_once_a_minute_s_budget_is_spent() -> None:
    clock = Clock()
    limit = RateLimit(None, max_tpm=6000, clock=clock, sleep=clock.sleep)
    assert limit.wait_turn() == 0.0
    limit.spent(6000)  # a minute's worth: the next may go at once (one minute of burst)
    assert limit.wait_turn() == 0.0
    limit.spent(3000)  # now 1.5 minutes are spent: wait 30 s
    assert limit.wait_turn() == pytest.approx(30.0)


def _starts(path: str, count: int, out: multiprocessing.Queue) -> None:  # type: ignore[type-arg]
    limit = RateLimit(Path(path), max_rpm=600)
    for _ in range(count):
        limit.wait_turn()
        out.put(time.time())


def test_processes_sharing_the_file_never_exceed_the_rate_together(tmp_path: Path) -> None:
    context = multiprocessing.get_context("spawn")
    out = context.Queue()
    workers = [context.Process(target=_starts, args=(str(tmp_path / "rate"), 6, out)) for _ in range(3)]
    for w in workers:
        w.start()
    starts = sorted(out.get(timeout=60) for _ in range(18))
    for w in workers:
        w.join(timeout=30)
    gaps = [b - a for a, b in itertools.pairwise(starts)]
    assert min(gaps) >= 0.1 - 0.02, gaps  # 600 a minute: one every 0.1 s across all three processes


def test_a_429_with_retry_after_holds_back_a_caller_in_another_thread() -> None:
    from nesycr.reasoning.llm.client import ChatClient
    from nesycr.reasoning.llm.endpoint import Endpoint
    from nesycr.reasoning.llm.reasoner import LLMReasoner

    arrivals: list[float] = []

    def over_limit(body: object, request: object) -> object:
        arrivals.append(time.monotonic())
        return error(429, "over the limit", headers={"Retry-After": "1.5"})

    def answer(body: object, request: object) -> object:
        arrivals.append(time.monotonic())
        return completion(GOOD["label_transition"])

    with running_server() as server:
        FakeVLM().install(server).queue(over_limit, answer, answer)
        settings = settings_for(server)
        limit = RateLimit(None)
        callers = [
            LLMReasoner(settings, endpoint=Endpoint(settings, ChatClient(settings, environ={}, limit=limit)))
            for _ in range(2)
        ]
        threads = [threading.Thread(target=c.label_transition, args=(transition_request(),)) for c in callers]
        threads[0].start()
        while not arrivals:  # the second caller comes after the first was told to wait
            time.sleep(0.01)
        time.sleep(0.2)
        threads[1].start()
        for t in threads:
            t.join(timeout=30)
    assert len(arrivals) == 3
    assert min(arrivals[1:]) - arrivals[0] >= 1.4, "neither caller sent again before the Retry-After ran out"


def test_a_budget_of_nothing_is_refused() -> None:
    with pytest.raises(ConfigError, match="max_rpm"):
        LLMSettings.from_options(max_rpm=0)
