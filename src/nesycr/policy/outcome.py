"""What one run of a policy program produced: a status, a message, and every API call it made."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

PlainValue = None | bool | int | float | str | tuple["PlainValue", ...]
"""Data that crossed the sandbox boundary, frozen (lists become tuples) so records are hashable."""


class PolicyStatus(StrEnum):
    """How a run ended. Only `completed` means the program ran to its end."""

    COMPLETED = "completed"
    REJECTED = "rejected"
    """The static check refused it; it never ran."""
    ERROR = "error"
    """It raised an exception it did not catch (an API error included), or the worker crashed."""
    TIMEOUT = "timeout"
    """It ran past its CPU-time or wall-clock limit."""
    MEMORY = "memory"
    """It ran out of its memory limit."""
    KILLED = "killed"
    """The sandbox stopped it for too many API calls or too much output, or a signal ended it."""


@dataclass(frozen=True)
class ApiCall:
    """One API call as the parent executed it."""

    name: str
    args: tuple[PlainValue, ...]
    kwargs: tuple[tuple[str, PlainValue], ...]
    line: int
    """Line of the program that made the call."""
    ok: bool
    result: PlainValue = None
    error_type: str = ""
    error: str = ""
    seconds: float = field(default=0.0, compare=False)

    def __str__(self) -> str:
        parts = [_text(a) for a in self.args] + [f"{k}={_text(v)}" for k, v in self.kwargs]
        call = f"{self.name}({', '.join(parts)})"
        return call if self.ok else f"{call} -> {self.error_type}: {self.error}"

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "args": [_thaw(a) for a in self.args],
            "kwargs": {k: _thaw(v) for k, v in self.kwargs},
            "line": self.line,
            "ok": self.ok,
            "result": _thaw(self.result),
            "error_type": self.error_type,
            "error": self.error,
            "seconds": self.seconds,
        }


@dataclass(frozen=True)
class PolicyOutcome:
    """The recorded result of one run; every way a run can end yields one."""

    status: PolicyStatus
    message: str
    api_calls: tuple[ApiCall, ...] = ()
    stdout: str = ""
    """What the program printed (the last `max_output_bytes` of it when it printed too much)."""
    line: int = 0
    """Program line of the failure, when one is known."""
    cpu_seconds: float = field(default=0.0, compare=False)
    """CPU time of the worker process (not of the API calls, which run in the parent)."""
    wall_seconds: float = field(default=0.0, compare=False)

    @property
    def ok(self) -> bool:
        return self.status is PolicyStatus.COMPLETED

    @property
    def failed_calls(self) -> tuple[ApiCall, ...]:
        return tuple(call for call in self.api_calls if not call.ok)

    def to_dict(self) -> dict[str, Any]:
        return {
            "status": self.status.value,
            "message": self.message,
            "api_calls": [call.to_dict() for call in self.api_calls],
            "stdout": self.stdout,
            "line": self.line,
            "cpu_seconds": self.cpu_seconds,
            "wall_seconds": self.wall_seconds,
        }


def _text(value: PlainValue) -> str:
    if isinstance(value, tuple):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    return repr(value)


def _thaw(value: PlainValue) -> Any:
    return [_thaw(v) for v in value] if isinstance(value, tuple) else value
