"""The parent's end of the worker channel: framed JSON with a deadline on every read.

The frame format is the worker's (4-byte big-endian length, UTF-8 JSON). The parent
never blocks without a deadline: it waits with `poll`, so a worker that hangs is
noticed when the wall-clock limit passes, and every frame is bounded in size, so a
worker cannot make the parent buffer without end.
"""

from __future__ import annotations

import json
import os
import select
import struct
import time
from typing import Any

from nesycr.errors import SandboxError

_HEADER = struct.Struct(">I")


class WorkerGone(SandboxError):
    """The worker closed its end (it exited or was killed)."""


class ProtocolViolation(SandboxError):
    """The worker sent something that is not a well-formed message of the protocol."""


class ParentChannel:
    """Reads and writes frames on the worker's stdout and stdin descriptors."""

    def __init__(self, read_fd: int, write_fd: int, *, max_frame_bytes: int) -> None:
        self.read_fd = read_fd
        self.write_fd = write_fd
        self.max_frame_bytes = max_frame_bytes
        self.buffer = bytearray()
        # poll, not select: select fails on descriptors above 1023, which a long benchmark may reach.
        self.poller = select.poll()
        self.poller.register(read_fd, select.POLLIN | select.POLLHUP | select.POLLERR)

    def send(self, message: dict[str, Any]) -> None:
        payload = json.dumps(message, separators=(",", ":")).encode("utf-8")
        view = memoryview(_HEADER.pack(len(payload)) + payload)
        try:
            while view:
                view = view[os.write(self.write_fd, view) :]
        except BrokenPipeError:
            raise WorkerGone("the worker closed its input") from None

    def receive(self, deadline: float) -> dict[str, Any] | None:
        """The next message, or None once `deadline` (a `time.monotonic` value) has passed."""
        header = self._take(_HEADER.size, deadline)
        if header is None:
            return None
        (size,) = _HEADER.unpack(header)
        if size > self.max_frame_bytes:
            raise ProtocolViolation(f"a message of {size} bytes, more than the limit of {self.max_frame_bytes}")
        payload = self._take(size, deadline)
        if payload is None:
            return None
        try:
            message = json.loads(payload.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as error:
            raise ProtocolViolation(f"a message that is not UTF-8 JSON ({error})") from None
        if not isinstance(message, dict):
            raise ProtocolViolation(f"a message that is not a JSON object: {payload[:80]!r}")
        return message

    def _take(self, size: int, deadline: float) -> bytes | None:
        while len(self.buffer) < size:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return None
            if not self.poller.poll(max(1, int(remaining * 1000))):
                continue
            chunk = os.read(self.read_fd, 1 << 16)
            if not chunk:
                raise WorkerGone("the worker closed its output")
            self.buffer.extend(chunk)
        taken = bytes(self.buffer[:size])
        del self.buffer[:size]
        return taken
