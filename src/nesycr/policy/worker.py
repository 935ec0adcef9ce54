"""The child side of the sandbox: runs one checked program under process limits.

Started by `sandbox.run_policy` as `python -S -P worker.py` with an environment that
holds only `PYTHONHASHSEED=0`, so it loads the standard library and nothing else: no
site-packages, no project code, no simulator, no user settings. (This file therefore
imports nothing from the project, and repeats the few lines of framing it shares with
`channel.py`.) It reads one start message (the program,
the names to bind, the limits) from the parent, lowers its own resource limits, and
runs the program with a namespace holding only the safe builtins, the sandbox's
exception classes and one stub per API function. A stub sends the call to the parent,
which owns the real API, and waits for the value or the error.

Messages are 4-byte big-endian lengths followed by UTF-8 JSON, in both directions, on
the worker's stdin and stdout; those two descriptors are moved aside and replaced with
/dev/null first, so nothing else in the process can write into the channel.
"""

from __future__ import annotations

import builtins
import gc
import json
import os
import resource
import struct
import sys
import traceback
from collections.abc import Callable
from types import FrameType
from typing import Any

MEMORY_EXIT_CODE = 3
"""Exit status when the program ran out of memory and even the report could not be sent."""
PROGRAM_FILENAME = "<policy>"
_HEADER = struct.Struct(">I")
_MAX_DEPTH = 16
_MAX_MESSAGE_CHARS = 2000
_SCALAR_TYPES = frozenset({type(None), bool, int, float, str})


class Channel:
    """Length-prefixed JSON messages over two raw file descriptors."""

    def __init__(self, read_fd: int, write_fd: int) -> None:
        self.read_fd = read_fd
        self.write_fd = write_fd

    def send(self, message: dict[str, Any], *, limit: int | None = None, what: str = "a message") -> None:
        payload = json.dumps(message, separators=(",", ":")).encode("utf-8")
        if limit is not None and len(payload) > limit:
            raise ValueError(f"{what} takes {len(payload)} bytes, more than the sandbox's limit of {limit}")
        data = _HEADER.pack(len(payload)) + payload
        view = memoryview(data)
        while view:
            written = os.write(self.write_fd, view)
            view = view[written:]

    def receive(self) -> dict[str, Any]:
        (size,) = _HEADER.unpack(self._read_exactly(_HEADER.size))
        message = json.loads(self._read_exactly(size).decode("utf-8"))
        if not isinstance(message, dict):
            raise RuntimeError(f"sandbox protocol: expected a JSON object from the parent, got {message!r:.80}")
        return message

    def _read_exactly(self, size: int) -> bytes:
        chunks: list[bytes] = []
        while size:
            chunk = os.read(self.read_fd, min(size, 1 << 20))
            if not chunk:
                raise EOFError("sandbox protocol: the parent closed the channel")
            chunks.append(chunk)
            size -= len(chunk)
        return b"".join(chunks)


class ApiError(Exception):
    """Base, inside the program, of every error an API call raised in the parent process."""

    def __init__(self, message: str = "") -> None:
        Exception.__init__(self, message)


def plain(value: object, where: str, depth: int = 0) -> object:
    """The value as JSON-ready plain data (tuples become lists), or a TypeError naming `where`.

    A flat list of scalars is checked in C (`map`, `set`), with no Python call per item: under
    the memory watch's tracer a walk of a huge argument would spend the program's CPU time,
    and the call would end as a timeout instead of being refused for its size.
    """
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, list | tuple):
        if depth >= _MAX_DEPTH:
            raise TypeError(f"{where} is nested more than {_MAX_DEPTH} lists deep")
        if set(map(type, value)) <= _SCALAR_TYPES:
            return list(value)
        return [plain(item, where, depth + 1) for item in value]
    raise TypeError(f"{where} must be a number, string, bool, None or a list of them, not {type(value).__name__}")


class Namespace:
    """Builds the program's names and turns the parent's replies into values or exceptions.

    Everything the program may name lives in its `__builtins__` mapping, so the program's
    own globals hold only what it assigns, and nothing else is reachable by name.
    """

    def __init__(self, start: dict[str, Any], channel: Channel) -> None:
        self.channel = channel
        self.output_left = int(start["limits"]["max_output_bytes"]) + 1
        self.max_call_bytes = int(start["limits"]["max_call_bytes"])
        self.classes: dict[str, type[BaseException]] = {name: getattr(builtins, name) for name in start["exceptions"]}
        self.classes["ApiError"] = ApiError
        for name, parent in start["errors"]:
            self.classes[name] = type(name, (self.classes[parent],), {"__doc__": f"Mirror of the API's {name}."})
        self.api_classes: dict[str, type[BaseException]] = {}
        self.builtins: dict[str, Any] = {name: getattr(builtins, name) for name in start["builtins"]}
        self.builtins["print"] = self.print
        self.builtins.update(self.classes)
        for name in start["api"]:
            self.builtins[name] = self.stub(name)
        self.globals: dict[str, Any] = {"__builtins__": self.builtins}

    def stub(self, name: str) -> Callable[..., object]:
        def call(*args: object, **kwargs: object) -> object:
            message = {
                "op": "call",
                "name": name,
                "args": [plain(arg, f"argument {i + 1} of {name}") for i, arg in enumerate(args)],
                "kwargs": {key: plain(arg, f"argument {key!r} of {name}") for key, arg in kwargs.items()},
                "line": sys._getframe(1).f_lineno,
            }
            self.channel.send(message, limit=self.max_call_bytes, what=f"the call to {name}")
            reply = self.channel.receive()
            if reply["ok"]:
                return reply["value"]
            raise self.api_error(reply["type"], reply["bases"], reply["message"])

        call.__name__ = call.__qualname__ = name
        return call

    def api_error(self, type_name: str, bases: list[str], message: str) -> BaseException:
        """An exception named as in the parent, under `ApiError` and the nearest class the program knows.

        `bases` is the parent's method resolution order by name, so an API `ValueError` is
        caught by `except ValueError:` and an `EmbodimentError` by `except EnvError:`.
        """
        cls = self.classes.get(type_name)
        if cls is None or not issubclass(cls, ApiError):
            cls = self.api_classes.get(type_name)
        if cls is None:
            known = next((self.classes[b] for b in bases if b in self.classes), ApiError)
            parents = (known,) if issubclass(known, ApiError) else (ApiError, known)
            cls = self.api_classes[type_name] = type(type_name, parents, {})
        return cls(message)

    def print(self, *values: object, sep: str | None = " ", end: str | None = "\n") -> None:
        """Like print, but to the parent; past the output limit the parent stops the run."""
        if not isinstance(sep, str | None) or not isinstance(end, str | None):
            raise TypeError("print: sep and end must be strings or None")
        text = (" " if sep is None else sep).join(str(v) for v in values) + ("\n" if end is None else end)
        if self.output_left > 0:
            # Lone surrogates cannot be written as UTF-8 anywhere downstream: replace them here.
            data = text[: self.output_left].encode("utf-8", "replace")
            self.output_left -= len(data)
            self.channel.send({"op": "print", "text": data.decode("utf-8")})


def apply_limits(limits: dict[str, Any]) -> None:
    """Lower this process's limits; the kernel then enforces them on the program."""
    cpu = int(limits["cpu_seconds"])
    memory = int(limits["memory_bytes"])
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 1))
    resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    resource.setrlimit(resource.RLIMIT_FSIZE, (1 << 20, 1 << 20))
    resource.setrlimit(resource.RLIMIT_NOFILE, (32, 32))
    # Refuses fork to an unprivileged user; the kernel does not apply it to root.
    resource.setrlimit(resource.RLIMIT_NPROC, (0, 0))


def program_line(error: BaseException) -> int:
    """The line of the program where the error surfaced (the innermost program frame)."""
    lines = [frame.lineno for frame in traceback.extract_tb(error.__traceback__) if frame.filename == PROGRAM_FILENAME]
    return lines[-1] if lines and lines[-1] is not None else 0


def describe(error: BaseException) -> dict[str, Any]:
    text = str(error)
    if len(text) > _MAX_MESSAGE_CHARS:
        text = text[:_MAX_MESSAGE_CHARS] + "..."
    return {
        "type": type(error).__name__,
        "message": text,
        "line": program_line(error),
        "api": isinstance(error, ApiError),
    }


class MemoryWatch:
    """Notices every MemoryError, including one the program catches with `except Exception:`.

    Reaching the memory limit is a failure of the run even when the program recovers, so
    a trace function watches for the exception events of every frame. Line events are
    switched off, so the cost is one Python call per function call, not per line.
    CPython turns tracing off if the trace function itself fails (a RecursionError at
    the stack limit can do that); the address-space limit holds either way, only the
    report of a caught MemoryError is then lost.
    """

    def __init__(self) -> None:
        self.exhausted = False

    def __enter__(self) -> MemoryWatch:
        sys.settrace(self.on_call)
        return self

    def __exit__(self, *exc_info: object) -> None:
        sys.settrace(None)

    def on_call(self, frame: FrameType, event: str, arg: Any) -> Any:
        frame.f_trace_lines = False
        return self.on_event

    def on_event(self, frame: FrameType, event: str, arg: Any) -> Any:
        if event == "exception" and isinstance(arg, tuple) and issubclass(arg[0], MemoryError):
            self.exhausted = True
        return self.on_event


def run(channel: Channel) -> None:
    start = channel.receive()
    apply_limits(start["limits"])
    namespace = Namespace(start, channel)
    out_of_memory = {"op": "end", "status": "memory", "message": "the program ran out of memory"}
    end: dict[str, Any]
    recursion_ended_it = False
    with MemoryWatch() as watch:
        try:
            code = compile(start["source"], PROGRAM_FILENAME, "exec")
            exec(code, namespace.globals)
        except MemoryError:
            end = out_of_memory
        except Exception as error:
            end = {"op": "end", "status": "error", **describe(error)}
            recursion_ended_it = isinstance(error, RecursionError)
        else:
            end = {"op": "end", "status": "completed"}
        blinded = sys.gettrace() is None
    if watch.exhausted:
        end = out_of_memory
    elif blinded and not recursion_ended_it:
        # Only a trace call at the recursion limit switches the watch off: the program reached
        # that limit and carried on, and from there on a caught MemoryError would go unseen.
        end = {
            "op": "end",
            "status": "memory",
            "message": "the program reached the recursion limit and carried on after it; a limit reached "
            "is a failure, whatever the program catches",
        }
    # The exception and its frames are gone here; drop the program's data before reporting.
    namespace.globals.clear()
    gc.collect()
    channel.send(end)


def main() -> None:
    channel = Channel(os.dup(0), os.dup(1))
    null = os.open(os.devnull, os.O_RDWR)
    os.dup2(null, 0)
    os.dup2(null, 1)
    os.close(null)
    try:
        run(channel)
    except MemoryError:
        os._exit(MEMORY_EXIT_CODE)


if __name__ == "__main__":
    main()
