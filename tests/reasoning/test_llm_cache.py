"""The on-disk cache keyed by the full request, and replay that fails fast on a miss."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from nesycr.errors import ReasonerError, ReplayMissError
from nesycr.reasoning.llm.cache import ResponseCache
from nesycr.reasoning.llm.reasoner import LLMReasoner
from nesycr.reasoning.llm.request import ChatReply, ChatRequest, user_message
from nesycr.reasoning.llm.settings import CacheMode, LLMSettings, OutputMode
from nesycr.reasoning.protocol import Image
from tests.reasoning.llm_fake_server import FakeVLM
from tests.reasoning.llm_testkit import (
    PNG,
    cache_files,
    code_request,
    patch_request,
    reasoner_for,
    running_server,
    settings_for,
    transition_request,
)


def request(**changes: object) -> ChatRequest:
    values: dict[str, object] = dict(
        stage="label_transition",
        model="m",
        messages=({"role": "system", "content": "s"}, user_message("u", (Image("top", PNG),))),
        mode=OutputMode.TEXT,
        params={"reasoning_effort": "low"},
    )
    values.update(changes)
    return ChatRequest(**values)  # type: ignore[arg-type]


def test_the_key_covers_model_messages_images_and_parameters() -> None:
    base = request().key()
    assert request().key() == base
    assert request(model="m2").key() != base
    assert request(params={"reasoning_effort": "high"}).key() != base
    assert request(mode=OutputMode.JSON_OBJECT).key() != base
    other_image = ({"role": "system", "content": "s"}, user_message("u", (Image("top", PNG + b"\x00"),)))
    assert request(messages=other_image).key() != base
    other_caption = ({"role": "system", "content": "s"}, user_message("u", (Image("front", PNG),)))
    assert request(messages=other_caption).key() != base


def test_entries_are_written_atomically_and_hold_images_by_hash(tmp_path: Path) -> None:
    cache = ResponseCache(tmp_path, CacheMode.READ_WRITE)
    path = cache.store(request(), ChatReply("answer", 10, 2, 0.5))
    assert path.parent.parent == tmp_path and path.name == f"{request().key()}.json"
    assert not list(tmp_path.rglob("*.tmp"))
    text = path.read_text()
    assert "base64" not in text and "sha256:" in text
    entry = json.loads(text)
    assert entry["reply"]["text"] == "answer" and entry["stage"] == "label_transition"
    hit = cache.lookup(request())
    assert hit == ChatReply("answer", 10, 2, 0.5, cached=True)
    assert cache.lookup(request(model="other")) is None


def test_a_corrupt_entry_says_which_file_to_delete(tmp_path: Path) -> None:
    cache = ResponseCache(tmp_path, CacheMode.READ_WRITE)
    path = cache.store(request(), ChatReply("answer"))
    path.write_text("{not json")
    with pytest.raises(ReasonerError, match=f"{path.name}.*delete it"):
        cache.lookup(request())


def test_replay_refuses_to_record_and_needs_its_folder(tmp_path: Path) -> None:
    with pytest.raises(ReplayMissError, match=r"does not exist"):
        ResponseCache(tmp_path / "missing", CacheMode.REPLAY)
    cache = ResponseCache(tmp_path, CacheMode.REPLAY)
    with pytest.raises(ReplayMissError, match=r"no recorded answer for stage 'label_transition'.*Record it again"):
        cache.lookup(request())
    with pytest.raises(ReasonerError, match=r"opened for replay"):
        cache.store(request(), ChatReply("x"))


def _episode(reasoner: LLMReasoner) -> tuple[object, ...]:
    return (
        reasoner.label_transition(transition_request()),
        reasoner.propose_patch(patch_request()),
        reasoner.write_code(code_request()),
    )


def test_a_recorded_run_replays_exactly_with_the_server_stopped(tmp_path: Path) -> None:
    with running_server() as server:
        fake = FakeVLM().install(server)
        fake.queue("garbage without sections")
        settings = settings_for(server, cache_dir=tmp_path, output_mode="auto")
        recording = reasoner_for(settings)
        recorded = _episode(recording)
        base_url = settings.base_url
        sent = len(fake.bodies)
    assert sent == 4
    assert len(cache_files(tmp_path)) == 4
    replay_settings = LLMSettings(
        model="fake-vlm",
        base_url=base_url,
        output_mode="auto",
        cache_dir=tmp_path,
        cache_mode="replay",
        timeout_s=5.0,
        connect_timeout_s=2.0,
        max_retries=2,
        backoff_s=0.5,
    )
    replaying = reasoner_for(replay_settings)
    assert _episode(replaying) == recorded
    before, after = recording.usage(), replaying.usage()
    for stage in ("label_transition", "propose_patch", "write_code"):
        assert after[stage].calls == before[stage].calls
        assert after[stage].input_tokens == before[stage].input_tokens
        assert after[stage].reasks == before[stage].reasks
        assert after[stage].cached == after[stage].calls and before[stage].cached == 0
    assert after["label_transition"].reasks == 1


def test_replay_needs_no_key_and_no_server(tmp_path: Path) -> None:
    (tmp_path / "ab").mkdir()
    reasoner = reasoner_for(LLMSettings(cache_dir=tmp_path, cache_mode="replay"))
    with pytest.raises(ReplayMissError, match=r"stage 'label_transition'"):
        reasoner.label_transition(transition_request())
    assert reasoner.usage()["label_transition"].failures == 1


def test_read_write_answers_repeats_from_disk(tmp_path: Path) -> None:
    with running_server() as server:
        fake = FakeVLM().install(server)
        settings = settings_for(server, cache_dir=tmp_path)
        first = reasoner_for(settings).label_transition(transition_request())
        second_reasoner = reasoner_for(settings)
        second = second_reasoner.label_transition(transition_request())
        assert len(fake.bodies) == 1
    assert first == second
    assert second_reasoner.usage()["label_transition"].cached == 1


def test_fallbacks_are_recorded_and_replayed(tmp_path: Path) -> None:
    with running_server() as server:
        fake = FakeVLM(reject_modes={"json_schema"}, reject_params={"reasoning_effort"}).install(server)
        settings = settings_for(server, cache_dir=tmp_path, output_mode="auto")
        recorded = reasoner_for(settings).label_transition(transition_request())
        assert len(fake.bodies) == 3
    assert len(cache_files(tmp_path)) == 3
    replay = reasoner_for(LLMSettings(model="fake-vlm", output_mode="auto", cache_dir=tmp_path, cache_mode="replay"))
    assert replay.label_transition(transition_request()) == recorded
    assert replay.endpoint.mode is OutputMode.JSON_OBJECT and replay.endpoint.dropped == {"reasoning_effort"}


def test_a_changed_prompt_misses_in_replay(tmp_path: Path) -> None:
    with running_server() as server:
        FakeVLM().install(server)
        reasoner_for(settings_for(server, cache_dir=tmp_path)).label_transition(transition_request())
    replay = reasoner_for(LLMSettings(model="fake-vlm", output_mode="text", cache_dir=tmp_path, cache_mode="replay"))
    with pytest.raises(ReplayMissError, match=r"prompt, model, parameters, images"):
        replay.label_transition(transition_request(instruction="Put only the red cube into the box."))
