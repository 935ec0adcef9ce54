"""One request budget for every caller of a run: requests and tokens per minute, and a shared back-off.

All the episodes of a run, in any thread of any worker process on the machine (or on any
node, given a file every node sees), wait on one small state file under an exclusive lock:
the time the next request may start, the time the token budget is spent up to, and the time
a server's 429 told everyone to wait until. So a run never sends faster than `max_rpm`
requests or `max_tpm` tokens a minute, and one caller's 429 with Retry-After holds back every
caller, not just itself. Without a file, the same rules hold within the process.

The token budget is charged after each answer with what it really cost, and a request waits
until the budget spent is back within one minute's allowance: bursts stay within a minute's
worth, the mean within the rate.
"""

from __future__ import annotations

import fcntl
import json
import os
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, fields
from pathlib import Path

from nesycr.errors import ConfigError


@dataclass
class _State:
    next_start: float = 0.0
    """When the next request may start (requests per minute)."""
    tokens_until: float = 0.0
    """The time up to which the tokens already spent use the budget (tokens per minute)."""
    blocked_until: float = 0.0
    """A server's Retry-After, for every caller."""


class RateLimit:
    """The shared budget; `path` None keeps it in this process only."""

    def __init__(
        self,
        path: Path | None,
        *,
        max_rpm: float | None = None,
        max_tpm: float | None = None,
        clock: Callable[[], float] = time.time,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.path = path
        self.max_rpm = max_rpm
        self.max_tpm = max_tpm
        self._clock = clock
        self._sleep = sleep
        self._lock = threading.Lock()
        self._local = _State()
        if path is not None:
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                path.touch(exist_ok=True)
            except OSError as exc:
                raise ConfigError(f"cannot use {path} as the run's shared rate-limit file: {exc.strerror}") from None

    @contextmanager
    def _state(self) -> Iterator[_State]:
        with self._lock:
            if self.path is None:
                yield self._local
                return
            with open(self.path, "r+", encoding="utf-8") as handle:
                fcntl.flock(handle, fcntl.LOCK_EX)
                text = handle.read()
                try:
                    data = json.loads(text) if text.strip() else {}
                except ValueError:
                    data = {}  # a torn write of a killed caller: start the budget afresh
                state = _State(**{f.name: float(data.get(f.name, 0.0)) for f in fields(_State)})
                yield state
                handle.seek(0)
                handle.truncate()
                handle.write(json.dumps(asdict(state)))
                handle.flush()
                os.fsync(handle.fileno())

    def wait_turn(self, sleep: Callable[[float], None] | None = None) -> float:
        """Wait until this caller may send, reserve its slot, and return the seconds waited.

        A hold or a spent token budget is looked at again after each wait, since another caller
        may have met a 429 meanwhile; `sleep` waits (the caller's, so that a test can record it).
        """
        pause = sleep or self._sleep
        waited = 0.0
        while True:
            with self._state() as state:
                now = self._clock()
                ready = state.blocked_until
                if self.max_tpm:
                    ready = max(ready, state.tokens_until - 60.0)
                if ready <= now:
                    start = now
                    if self.max_rpm:
                        start = max(now, state.next_start)
                        state.next_start = start + 60.0 / self.max_rpm
                    break
            pause(ready - now)
            waited += ready - now
        if start > now:
            pause(start - now)
            waited += start - now
        return waited

    def spent(self, tokens: int) -> None:
        """Charge one answer's tokens (input and output) to the budget."""
        if not self.max_tpm or tokens <= 0:
            return
        with self._state() as state:
            now = self._clock()
            state.tokens_until = max(state.tokens_until, now) + 60.0 * tokens / self.max_tpm

    def hold(self, seconds: float) -> None:
        """Make every caller wait `seconds` from now (a 429's Retry-After, or the back-off after it)."""
        with self._state() as state:
            state.blocked_until = max(state.blocked_until, self._clock() + seconds)


_SHARED: dict[tuple[str, str, float | None, float | None], RateLimit] = {}
_SHARED_LOCK = threading.Lock()


def shared_limit(endpoint: str, path: Path | None, max_rpm: float | None, max_tpm: float | None) -> RateLimit:
    """The one limiter of this process for an endpoint and budget, shared by every reasoner of every thread."""
    key = (endpoint, str(path) if path is not None else "", max_rpm, max_tpm)
    with _SHARED_LOCK:
        if key not in _SHARED:
            _SHARED[key] = RateLimit(path, max_rpm=max_rpm, max_tpm=max_tpm)
        return _SHARED[key]
