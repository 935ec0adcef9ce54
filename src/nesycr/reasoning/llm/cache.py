"""An on-disk response cache keyed by the hash of the full request, and strict replay.

Each entry is one JSON file, `<dir>/<key[:2]>/<key>.json`, written atomically (a temporary
file in the same folder, flushed, then renamed), so a killed run never leaves half an
entry and two runs sharing a folder never read a torn one. An entry holds the request
(images by hash), and either the answer with its recorded cost or the server's rejection
of the output format or a parameter. In replay mode a request that is not there stops the
run with `ReplayMissError`: a replayed run never quietly reaches a server.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

from nesycr.errors import ConfigError, ReasonerError, ReplayMissError
from nesycr.reasoning.llm.request import ChatReply, ChatRequest, Rejection, canonical_json
from nesycr.reasoning.llm.settings import CacheMode

FORMAT_VERSION = 1
Outcome = ChatReply | Rejection


class ResponseCache:
    """The answers of one or more runs, by request key; `mode` is read-write or replay."""

    def __init__(self, directory: Path, mode: CacheMode) -> None:
        if mode is CacheMode.OFF:
            raise ReasonerError("a ResponseCache is for modes 'read-write' and 'replay'; with 'off' make none")
        self.directory = Path(directory)
        self.mode = mode
        if self.directory.exists() and not self.directory.is_dir():
            raise ConfigError(f"cache_dir {self.directory} is a file, not a folder; point it at a folder")
        if mode is CacheMode.READ_WRITE:
            try:
                self.directory.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise ConfigError(
                    f"cache_dir {self.directory} cannot be created ({exc.strerror}); point it at a writable folder"
                ) from None
        if mode is CacheMode.REPLAY and not self.directory.is_dir():
            raise ReplayMissError(
                f"replay cache folder {self.directory} does not exist: point cache_dir at the folder "
                "of the recorded run, or record one with cache mode 'read-write'"
            )

    def path(self, key: str) -> Path:
        return self.directory / key[:2] / f"{key}.json"

    def lookup(self, request: ChatRequest) -> Outcome | None:
        """The recorded outcome; None on a miss in read-write mode; `ReplayMissError` in replay mode."""
        key = request.key()
        path = self.path(key)
        if not path.is_file():
            if self.mode is CacheMode.REPLAY:
                raise ReplayMissError(
                    f"replay: no recorded answer for stage {request.stage!r} (model {request.model!r}, "
                    f"key {key[:16]}) in {self.directory}. The run asks something the recorded run did not: "
                    "the prompt, model, parameters, images or the order of the pipeline changed. Record it "
                    "again with cache mode 'read-write' and a server."
                )
            return None
        return self._read(path)

    def store(self, request: ChatRequest, outcome: Outcome) -> Path:
        if self.mode is not CacheMode.READ_WRITE:
            raise ReasonerError(f"the cache in {self.directory} is opened for replay; it records nothing")
        key = request.key()
        entry: dict[str, Any] = {
            "version": FORMAT_VERSION,
            "key": key,
            "stage": request.stage,
            "request": request.summary(),
        }
        if isinstance(outcome, ChatReply):
            entry["reply"] = outcome.to_json()
        else:
            entry["rejection"] = outcome.to_json()
        path = self.path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{key[:8]}.", suffix=".tmp")
        try:
            with os.fdopen(handle, "w", encoding="utf-8") as out:
                out.write(canonical_json(entry))
                out.flush()
                os.fsync(out.fileno())
            os.replace(temporary, path)
        except BaseException:
            Path(temporary).unlink(missing_ok=True)
            raise
        return path

    def __len__(self) -> int:
        return sum(1 for _ in self.directory.glob("??/*.json")) if self.directory.is_dir() else 0

    @staticmethod
    def _read(path: Path) -> Outcome:
        try:
            entry = json.loads(path.read_text(encoding="utf-8"))
            if entry.get("version") != FORMAT_VERSION:
                raise ValueError(f"format version {entry.get('version')!r}, expected {FORMAT_VERSION}")
            if "reply" in entry:
                return ChatReply.from_json(entry["reply"])
            return Rejection.from_json(entry["rejection"])
        except (ValueError, KeyError, TypeError) as exc:
            raise ReasonerError(
                f"cache entry {path} is unreadable ({exc}): delete it to record that answer again"
            ) from None
