"""Run a generated policy program against an API, in a separate, limited process.

The program runs in a worker process started fresh with `subprocess` (a fork that
executes a new interpreter at once, so nothing of the parent's simulator, GL context
or threads is inherited), with no site-packages and an empty environment. The worker
lowers its own limits (CPU time, address space, file size, no new processes) before
it compiles the program. Each API call travels to this process, which owns the real
API (and the simulator behind it), runs it, and sends back the value or the error.

Whatever happens, `run_policy` returns a `PolicyOutcome`: a refused program, a crash,
a timeout, an out-of-memory or an API error ends as a recorded failure with its
message. It raises only when the sandbox itself cannot work (`SandboxError`): the
worker does not start, or the API returns a value that cannot cross the boundary.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from nesycr.errors import PolicyRejected, SandboxError
from nesycr.policy.channel import ParentChannel, ProtocolViolation, WorkerGone
from nesycr.policy.check import CheckedProgram, check_program
from nesycr.policy.limits import Limits
from nesycr.policy.outcome import ApiCall, PlainValue, PolicyOutcome, PolicyStatus
from nesycr.policy.plain import NotPlainData, freeze, from_worker, to_worker
from nesycr.policy.vocabulary import SAFE_BUILTINS, SAFE_EXCEPTIONS, project_error_hierarchy
from nesycr.policy.worker import MEMORY_EXIT_CODE

WORKER = Path(__file__).with_name("worker.py")
_EXIT_GRACE_SECONDS = 2.0
MAX_CALL_BYTES = 1 << 20
"""Largest encoded API call: the API's arguments are names, numbers and short lists."""
_FRAME_OVERHEAD_BYTES = 1 << 16
_STDERR_TAIL_BYTES = 2000
_MAX_ERROR_CHARS = 4000

Api = Mapping[str, Callable[..., object]]


def run_policy(source: str, api: Api, limits: Limits | None = None) -> PolicyOutcome:
    """Check `source`, then run it with the functions of `api` as its only means of acting."""
    limits = limits or Limits()
    for name, function in api.items():
        if not callable(function):
            raise SandboxError(f"API entry {name!r} is a {type(function).__name__}, not a function")
    started = time.monotonic()
    try:
        program = check_program(source, api.keys())
    except PolicyRejected as rejection:
        return PolicyOutcome(
            PolicyStatus.REJECTED,
            str(rejection),
            line=rejection.line,
            wall_seconds=time.monotonic() - started,
        )
    return _Run(program, api, limits, started).execute()


@dataclass
class _Stop:
    """Why the parent ended the run early (it then kills the worker)."""

    status: PolicyStatus
    message: str


@dataclass
class _Run:
    """One run: the worker process, the conversation with it, and what was recorded."""

    program: CheckedProgram
    api: Api
    limits: Limits
    started: float
    calls: list[ApiCall] = field(default_factory=list)
    output: list[str] = field(default_factory=list)
    output_bytes: int = 0

    def execute(self) -> PolicyOutcome:
        with tempfile.TemporaryFile() as stderr:
            process = self._spawn(stderr)
            assert process.stdin is not None and process.stdout is not None
            channel = ParentChannel(
                process.stdout.fileno(),
                process.stdin.fileno(),
                max_frame_bytes=max(12 * (self.limits.max_output_bytes + 1), MAX_CALL_BYTES) + _FRAME_OVERHEAD_BYTES,
            )
            end: dict[str, Any] | None = None
            stop: _Stop | None = None
            try:
                end, stop = self._converse(channel)
            finally:
                status, cpu = _finish(process, kill=end is None)
                process.stdin.close()
                process.stdout.close()
            stderr.seek(max(0, stderr.seek(0, os.SEEK_END) - _STDERR_TAIL_BYTES))
            stderr_tail = stderr.read().decode("utf-8", "replace").strip()
        status_, message, line = self._judge(end, stop, status, cpu, stderr_tail)
        return PolicyOutcome(
            status_,
            message,
            api_calls=tuple(self.calls),
            stdout=self._stdout(),
            line=line,
            cpu_seconds=cpu,
            wall_seconds=time.monotonic() - self.started,
        )

    def _spawn(self, stderr: IO[bytes]) -> subprocess.Popen[bytes]:
        # -S: no site-packages; -P: no script folder on sys.path. The environment is replaced
        # whole (so no PYTHON* variable or secret reaches the worker); a fixed hash seed makes
        # a program's iteration over sets of strings the same on every run.
        command = [sys.executable, "-S", "-P", str(WORKER)]
        try:
            return subprocess.Popen(
                command,
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                stderr=stderr,
                env={"PYTHONHASHSEED": "0"},
                start_new_session=True,
                close_fds=True,
            )
        except OSError as error:
            raise SandboxError(f"could not start the sandbox worker {command}: {error}") from error

    def _converse(self, channel: ParentChannel) -> tuple[dict[str, Any] | None, _Stop | None]:
        deadline = self.started + self.limits.wall_seconds
        try:
            channel.send(self._start_message())
            while True:
                message = channel.receive(deadline)
                if message is None:
                    return None, _Stop(
                        PolicyStatus.TIMEOUT,
                        f"the program ran past its wall-clock limit ({self._wall_limit()})",
                    )
                op = message.get("op")
                if op == "end":
                    return message, None
                if op == "print":
                    stop = self._print(message)
                elif op == "call":
                    if len(self.calls) >= self.limits.max_api_calls:
                        return None, _Stop(
                            PolicyStatus.KILLED,
                            f"the program made more than {self.limits.max_api_calls} API calls",
                        )
                    reply, seconds = self._call(message)
                    deadline += min(seconds, self.limits.api_call_allowance_seconds)
                    channel.send(reply)
                    stop = None
                else:
                    raise ProtocolViolation(f"a message with unknown op {op!r}")
                if stop is not None:
                    return None, stop
        except WorkerGone:
            return None, None
        except (ProtocolViolation, NotPlainData) as error:
            return None, _Stop(PolicyStatus.KILLED, f"the sandbox worker broke the protocol: {error}")

    def _start_message(self) -> dict[str, Any]:
        return {
            "source": self.program.source,
            "api": sorted(self.program.api_names),
            "builtins": sorted(SAFE_BUILTINS - {"print"}),
            "exceptions": list(SAFE_EXCEPTIONS),
            "errors": [list(pair) for pair in project_error_hierarchy()],
            "limits": {
                "cpu_seconds": math.ceil(self.limits.cpu_seconds),
                "memory_bytes": self.limits.memory_mb << 20,
                "max_output_bytes": self.limits.max_output_bytes,
                "max_call_bytes": MAX_CALL_BYTES,
            },
        }

    def _print(self, message: dict[str, Any]) -> _Stop | None:
        text = message.get("text")
        if not isinstance(text, str):
            raise ProtocolViolation("a print message without text")
        data = text.encode("utf-8", "replace")
        self.output.append(data.decode("utf-8"))
        self.output_bytes += len(data)
        if self.output_bytes > self.limits.max_output_bytes:
            return _Stop(PolicyStatus.KILLED, f"the program printed more than {self.limits.max_output_bytes} bytes")
        return None

    def _call(self, message: dict[str, Any]) -> tuple[dict[str, Any], float]:
        """Run one API call here, record it, and build the reply for the worker."""
        name, args, kwargs, line = _parse_call(message, self.api)
        began = time.monotonic()
        try:
            value = self.api[name](*args, **kwargs)
        except Exception as error:
            seconds = time.monotonic() - began
            text = str(error)
            text = text if len(text) <= _MAX_ERROR_CHARS else text[:_MAX_ERROR_CHARS] + "..."
            record = ApiCall(
                name,
                _frozen_args(args),
                _frozen_kwargs(kwargs),
                line,
                ok=False,
                error_type=type(error).__name__,
                error=text,
                seconds=seconds,
            )
            self.calls.append(record)
            bases = [cls.__name__ for cls in type(error).__mro__]
            return {"ok": False, "type": type(error).__name__, "bases": bases, "message": text}, seconds
        seconds = time.monotonic() - began
        plain = to_worker(value, f"the value returned by API function {name!r}")
        self.calls.append(
            ApiCall(
                name,
                _frozen_args(args),
                _frozen_kwargs(kwargs),
                line,
                ok=True,
                result=freeze(plain),
                seconds=seconds,
            )
        )
        return {"ok": True, "value": plain}, seconds

    def _judge(
        self, end: dict[str, Any] | None, stop: _Stop | None, status: int, cpu: float, stderr_tail: str
    ) -> tuple[PolicyStatus, str, int]:
        """Status, message and failing line, from the worker's last word and how it exited."""
        if stop is not None:
            return stop.status, stop.message, 0
        if end is not None:
            return _from_end(end, self.limits)
        if os.WIFSIGNALED(status):
            number = os.WTERMSIG(status)
            if number == signal.SIGXCPU or (number == signal.SIGKILL and cpu >= math.ceil(self.limits.cpu_seconds)):
                return (
                    PolicyStatus.TIMEOUT,
                    f"the program ran past its CPU-time limit of {self._cpu_limit()} s",
                    0,
                )
            return PolicyStatus.KILLED, f"the sandbox worker was killed by {signal.Signals(number).name}", 0
        code = os.WEXITSTATUS(status)
        if code == MEMORY_EXIT_CODE:
            return (
                PolicyStatus.MEMORY,
                f"the program ran out of its {self.limits.memory_mb} MB memory limit",
                0,
            )
        detail = f": {stderr_tail}" if stderr_tail else ""
        return PolicyStatus.ERROR, f"the sandbox worker exited with status {code} before reporting{detail}", 0

    def _stdout(self) -> str:
        text = "".join(self.output)
        data = text.encode("utf-8")
        if len(data) <= self.limits.max_output_bytes:
            return text
        return data[-self.limits.max_output_bytes :].decode("utf-8", "ignore")

    def _cpu_limit(self) -> int:
        return math.ceil(self.limits.cpu_seconds)

    def _wall_limit(self) -> str:
        extra = sum(min(c.seconds, self.limits.api_call_allowance_seconds) for c in self.calls)
        return f"{self.limits.wall_seconds:g} s plus {extra:.1f} s allowed for {len(self.calls)} API calls"


def _parse_call(message: dict[str, Any], api: Api) -> tuple[str, list[Any], dict[str, Any], int]:
    name = message.get("name")
    if not isinstance(name, str) or name not in api:
        raise ProtocolViolation(f"a call to {name!r}, which is not an API function")
    args = from_worker(message.get("args"), f"the arguments of {name}")
    kwargs = message.get("kwargs")
    if not isinstance(args, list) or not isinstance(kwargs, dict):
        raise ProtocolViolation(f"a call to {name} without an argument list and keyword mapping")
    for key in kwargs:
        if not key.isidentifier() or key.startswith("_"):
            raise ProtocolViolation(f"a call to {name} with the keyword {key!r}")
    checked = {key: from_worker(value, f"argument {key!r} of {name}") for key, value in kwargs.items()}
    line = message.get("line")
    return name, args, checked, line if isinstance(line, int) else 0


def _frozen_args(args: list[Any]) -> tuple[PlainValue, ...]:
    return tuple(freeze(arg) for arg in args)


def _frozen_kwargs(kwargs: dict[str, Any]) -> tuple[tuple[str, Any], ...]:
    return tuple((key, freeze(value)) for key, value in kwargs.items())


def _from_end(end: dict[str, Any], limits: Limits) -> tuple[PolicyStatus, str, int]:
    status = end.get("status")
    if status == "completed":
        return PolicyStatus.COMPLETED, "the program ran to its end", 0
    if status == "memory":
        return PolicyStatus.MEMORY, f"the program ran out of its {limits.memory_mb} MB memory limit", 0
    if status == "error":
        reported = end.get("line")
        line = reported if isinstance(reported, int) else 0
        origin = " (raised by the API)" if end.get("api") else ""
        where = f"line {line}: " if line else ""
        return PolicyStatus.ERROR, f"{where}{end.get('type')}: {end.get('message')}{origin}", line
    return PolicyStatus.KILLED, f"the sandbox worker ended with an unknown status {status!r}", 0


def _finish(process: subprocess.Popen[bytes], *, kill: bool) -> tuple[int, float]:
    """Make sure the worker (and anything it started) is gone; its wait status and CPU seconds."""
    if not kill:
        waited = _wait(process.pid, _EXIT_GRACE_SECONDS)
        if waited is not None:
            process.returncode = os.waitstatus_to_exitcode(waited[0])
            return waited
    # An empty group means the worker has already exited and only waits to be reaped.
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGKILL)
    _, status, usage = os.wait4(process.pid, 0)
    process.returncode = os.waitstatus_to_exitcode(status)
    return status, usage.ru_utime + usage.ru_stime


def _wait(pid: int, seconds: float) -> tuple[int, float] | None:
    deadline = time.monotonic() + seconds
    while True:
        reaped, status, usage = os.wait4(pid, os.WNOHANG)
        if reaped:
            return status, usage.ru_utime + usage.ru_stime
        if time.monotonic() > deadline:
            return None
        time.sleep(0.005)
