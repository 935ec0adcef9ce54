"""Episode results and the append-only JSON Lines file of a run.

One line per episode, written whole with a single `write` on a file opened for append and
flushed to disk, so a run killed at any moment leaves every finished episode intact and at
most one torn last line, which `read_results` detects and `ResultLog` cuts off on resume.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any, Literal, TypeVar

from pydantic import BaseModel, ConfigDict, Field, field_validator

from nesycr.errors import BenchError, writable
from nesycr.reasoning.protocol import StageUsage

SubtaskOutcome = Literal["full_success", "partial_success", "fail"]
SUCCESS_OUTCOMES = frozenset({"full_success", "partial_success"})
Line = TypeVar("Line", bound=BaseModel)


class SubtaskResult(BaseModel):
    model_config = ConfigDict(frozen=True)

    task: str
    outcome: SubtaskOutcome


class ErrorRecord(BaseModel):
    """Something that went wrong in one stage of an episode; the episode still gets its line.

    The texts come from programs, models and exceptions, so they are made writable on the way in.
    """

    model_config = ConfigDict(frozen=True)

    stage: str
    kind: str
    message: str

    @field_validator("stage", "kind", "message", mode="before")
    @classmethod
    def _writable(cls, value: object) -> object:
        return writable(value) if isinstance(value, str) else value


class EpisodeResult(BaseModel):
    """Everything one episode produced: outcomes, goal order, errors, timings, reasoner calls."""

    model_config = ConfigDict(frozen=True)

    config: str
    episode_id: int
    seed: int
    method: str
    reasoner: str
    axis: str = ""
    density: str = ""
    subtasks: tuple[SubtaskResult, ...] = ()
    """Per-subtask outcomes in the order they were resolved (the reference's result list)."""
    n_subtasks: int = 0
    """How many subtasks the target task has, so an episode that resolved none still counts them."""
    goal_label: tuple[str, ...] = ()
    goal_sequence: tuple[str, ...] = ()
    demo_goal_sequence: tuple[str, ...] = ()
    errors: tuple[ErrorRecord, ...] = ()
    timings: dict[str, float] = Field(default_factory=dict)
    reasoner_usage: dict[str, StageUsage] = Field(default_factory=dict)
    """Per reasoner stage: calls, tokens, seconds, re-asks (the protocol's own record, validated)."""
    adaptation: dict[str, Any] = Field(default_factory=dict)
    policy_status: str = ""
    perturbation: str = ""
    """The demonstration's scene-graph perturbation (`drop=0.1`, `noise=0.1`), empty for none."""

    @property
    def key(self) -> str:
        return episode_key(self.config, self.episode_id, self.seed, self.method)

    @property
    def success(self) -> bool:
        """SR's indicator: every subtask of the task achieved (full or partial success)."""
        return (
            self.n_subtasks > 0
            and len(self.subtasks) == self.n_subtasks
            and all(s.outcome in SUCCESS_OUTCOMES for s in self.subtasks)
        )

    @property
    def goal_condition(self) -> float:
        """GC's term: the share of the task's subtasks that were achieved."""
        if self.n_subtasks == 0:
            return 0.0
        achieved = sum(1 for s in self.subtasks if s.outcome in SUCCESS_OUTCOMES)
        return achieved / self.n_subtasks


def episode_key(config: str, episode_id: int, seed: int, method: str) -> str:
    return f"{config}/{episode_id}/{seed}/{method}"


def complete_lines(path: Path) -> tuple[list[tuple[int, bytes]], int]:
    """The numbered complete, non-blank lines of an append-only file, and the byte length they span.

    A final line without its newline is a torn write from a killed run: it is left out and
    the returned length stops before it.
    """
    if not path.exists():
        return [], 0
    data = path.read_bytes()
    end = data.rfind(b"\n") + 1
    lines = [(number, raw) for number, raw in enumerate(data[:end].splitlines(), start=1) if raw.strip()]
    return lines, end


def cut_torn_line(path: Path, end: int) -> None:
    """Drop what follows the last complete line, so that an append after a crash starts a line of its own."""
    if path.exists() and path.stat().st_size != end:
        with path.open("r+b") as fh:
            fh.truncate(end)


def append_line(path: Path, line: bytes) -> None:
    """One whole line, with a single `write` on a file opened for append, flushed to disk."""
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        written = os.write(fd, line)
        if written != len(line):
            raise BenchError(f"short write to {path}: {written} of {len(line)} bytes; disk full?")
        os.fsync(fd)
    finally:
        os.close(fd)


def read_lines(path: Path, model: type[Line], what: str) -> tuple[list[Line], int]:
    """The complete lines of an append-only file as `model`s, and the byte length they span; a
    malformed complete line is an error, not skipped."""
    lines, end = complete_lines(path)
    read: list[Line] = []
    for number, raw in lines:
        try:
            read.append(model.model_validate_json(raw))
        except ValueError as exc:
            raise BenchError(
                f"{path}:{number}: not {what} ({exc.__class__.__name__}); "
                "the file was edited or written by another tool: move it away and rerun"
            ) from exc
    return read, end


def read_results(path: Path) -> tuple[list[EpisodeResult], int]:
    return read_lines(path, EpisodeResult, "an episode result")


class ResultLog:
    """The append-only results file of a run; refuses to record an episode twice."""

    def __init__(self, path: Path) -> None:
        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        existing, end = read_results(path)
        cut_torn_line(path, end)
        self._keys = {r.key for r in existing}
        self._results = existing

    @property
    def results(self) -> list[EpisodeResult]:
        return list(self._results)

    def __contains__(self, key: object) -> bool:
        return key in self._keys

    def append(self, result: EpisodeResult) -> None:
        if result.key in self._keys:
            raise BenchError(f"episode {result.key} is already in {self.path}; it is never counted twice")
        append_line(self.path, (result.model_dump_json() + "\n").encode())
        self._keys.add(result.key)
        self._results.append(result)


def unwritable(result: EpisodeResult, exc: Exception) -> EpisodeResult:
    """The line that stands for an episode whose own line could not be written: a failure, with why.

    Every text in it is escaped, so this one is always writable.
    """
    data = _escaped(result.model_dump(mode="python"))
    data["subtasks"] = [{"task": s["task"], "outcome": "fail"} for s in data["subtasks"]]
    message = f"the episode's line could not be written ({writable(str(exc))}); it is recorded as failed"
    data["errors"] = [*data["errors"], {"stage": "record", "kind": type(exc).__name__, "message": message}]
    return EpisodeResult.model_validate(data)


def _escaped(value: Any) -> Any:
    if isinstance(value, str):
        return writable(value)
    if isinstance(value, dict):
        return {_escaped(k): _escaped(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_escaped(v) for v in value]
    return value


def iter_results(paths: Iterable[Path]) -> Iterator[EpisodeResult]:
    for path in paths:
        yield from read_results(path)[0]


def dump_json(path: Path, payload: Any) -> None:
    """Write JSON atomically: a temporary file renamed over the target."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(payload, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, path)
