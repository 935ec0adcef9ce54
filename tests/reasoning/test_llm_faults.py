"""Server faults: bounded retries with backoff and Retry-After, fallbacks, clear errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from pytest_httpserver import HTTPServer

from nesycr.errors import ConfigError, EndpointError, ReasonerError
from nesycr.reasoning.llm.client import _retry_after
from nesycr.reasoning.llm.settings import LLMSettings, OutputMode
from tests.reasoning.llm_fake_server import FakeVLM, completion, drop, error, stall
from tests.reasoning.llm_testkit import GOOD, reasoner_for, settings_for, transition_request

LABEL = GOOD["label_transition"]




def fault(status: int, message: str, **headers: str):  # type: ignore[no-untyped-def]
    return lambda body, request: error(status, message, {k.replace("_", "-"): v for k, v in headers.items()})


def test_429_waits_the_retry_after_then_succeeds(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue(fault(429, "slow down", retry_after="3"), LABEL)
    sleeps: list[float] = []
    reasoner = reasoner_for(settings_for(server), sleeps)
    assert reasoner.label_transition(transition_request()).name == "GraspRedCube"
    assert sleeps == [3.0]
    assert reasoner.usage()["label_transition"].retries == 1
    assert reasoner.records()[0].retries == 1


def test_retry_after_ms_and_a_cap_on_long_waits(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue(fault(429, "busy", retry_after_ms="250"), fault(503, "busy", retry_after="9999"), LABEL)
    sleeps: list[float] = []
    reasoner_for(settings_for(server, retry_after_max_s=20.0), sleeps).label_transition(transition_request())
    assert sleeps == [0.25, 20.0]


def test_retry_after_as_an_http_date() -> None:
    assert _retry_after({"retry-after": "Wed, 21 Oct 2015 07:28:00 GMT"}) == 0.0
    assert _retry_after({"retry-after": "soon"}) is None
    assert _retry_after({}) is None


def test_500s_back_off_exponentially(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue(fault(500, "boom"), fault(502, "bad gateway"), LABEL)
    sleeps: list[float] = []
    reasoner_for(settings_for(server, backoff_s=0.5), sleeps).label_transition(transition_request())
    assert sleeps == [0.5, 1.0]


def test_a_server_that_keeps_failing_is_a_clear_bounded_error(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue(*[fault(500, "internal error")] * 5)
    sleeps: list[float] = []
    reasoner = reasoner_for(settings_for(server, max_retries=2), sleeps)
    with pytest.raises(EndpointError, match=r"failed 3 time\(s\).*HTTP 500: internal error.*max_retries"):
        reasoner.label_transition(transition_request())
    assert len(fake.bodies) == 3
    assert len(sleeps) == 2
    assert reasoner.usage()["label_transition"].failures == 1


def test_a_400_on_plain_text_is_not_retried(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue(fault(400, "context length exceeded"), LABEL)
    reasoner = reasoner_for(settings_for(server))
    with pytest.raises(EndpointError, match=r"refused the request.*context length exceeded"):
        reasoner.label_transition(transition_request())
    assert len(fake.bodies) == 1


def test_read_timeout_is_retried(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue(stall(1.0), LABEL)
    sleeps: list[float] = []
    reasoner = reasoner_for(settings_for(server, timeout_s=0.2), sleeps)
    assert reasoner.label_transition(transition_request()).name == "GraspRedCube"
    assert len(sleeps) == 1


def test_read_timeouts_past_the_retries_name_the_timeout(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue(stall(0.6), stall(0.6))
    reasoner = reasoner_for(settings_for(server, timeout_s=0.15, max_retries=1))
    with pytest.raises(EndpointError, match=r"read timeout of 0.15 s"):
        reasoner.label_transition(transition_request())


def test_a_dropped_connection_is_retried(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue(drop, LABEL)
    reasoner = reasoner_for(settings_for(server))
    assert reasoner.label_transition(transition_request()).name == "GraspRedCube"
    assert reasoner.usage()["label_transition"].retries == 1


def test_an_unreachable_server_is_a_clear_error() -> None:
    settings = LLMSettings(base_url="http://127.0.0.1:9/v1", max_retries=1, output_mode="text")
    with pytest.raises(EndpointError, match=r"connection failed"):
        reasoner_for(settings).label_transition(transition_request())


def test_a_body_without_choices_is_retried(server: HTTPServer, fake: FakeVLM) -> None:
    from werkzeug import Response

    fake.queue(lambda body, request: Response('{"id": "x"}', content_type="application/json"), LABEL)
    assert reasoner_for(settings_for(server)).label_transition(transition_request()).name == "GraspRedCube"


def test_content_sent_as_a_list_of_parts_is_read(server: HTTPServer, fake: FakeVLM) -> None:
    from werkzeug import Response

    body = {
        "id": "x",
        "object": "chat.completion",
        "created": 0,
        "model": "fake-vlm",
        "choices": [
            {
                "index": 0,
                "message": {"role": "assistant", "content": [{"type": "text", "text": LABEL}]},
                "finish_reason": "stop",
            }
        ],
    }
    fake.queue(lambda b, request: Response(json.dumps(body), content_type="application/json"))
    reasoner = reasoner_for(settings_for(server))
    assert reasoner.label_transition(transition_request()).name == "GraspRedCube"
    assert reasoner.usage()["label_transition"].input_tokens == 0


def test_a_server_rejecting_json_schema_falls_back_to_json_object_for_the_session(
    server: HTTPServer, fake: FakeVLM
) -> None:
    fake.reject_modes = {"json_schema"}
    reasoner = reasoner_for(settings_for(server, output_mode="auto"))
    reasoner.label_transition(transition_request())
    reasoner.label_transition(transition_request(index=3))
    modes = [b.get("response_format", {}).get("type", "text") for b in fake.bodies]
    assert modes == ["json_schema", "json_object", "json_object"]
    assert reasoner.endpoint.mode is OutputMode.JSON_OBJECT
    system = fake.bodies[1]["messages"][0]["content"]
    assert "single JSON object" in system and '"effects"' in system


def test_a_server_rejecting_both_json_forms_gets_plain_text(server: HTTPServer, fake: FakeVLM) -> None:
    fake.reject_modes = {"json_schema", "json_object"}
    reasoner = reasoner_for(settings_for(server, output_mode="auto"))
    assert reasoner.label_transition(transition_request()).name
    assert [b.get("response_format", {}).get("type", "text") for b in fake.bodies] == [
        "json_schema",
        "json_object",
        "text",
    ]
    assert "four headed sections" in fake.bodies[-1]["messages"][0]["content"]


def test_an_explicit_output_mode_is_not_silently_weakened(server: HTTPServer, fake: FakeVLM) -> None:
    fake.reject_modes = {"json_schema"}
    with pytest.raises(EndpointError, match=r"refused json_schema output.*set output_mode to 'auto'"):
        reasoner_for(settings_for(server, output_mode="json_schema")).label_transition(transition_request())


def test_a_refused_parameter_is_dropped_for_the_session(server: HTTPServer, fake: FakeVLM) -> None:
    fake.reject_params = {"reasoning_effort"}
    reasoner = reasoner_for(settings_for(server, temperature=0.0))
    reasoner.label_transition(transition_request())
    reasoner.label_transition(transition_request(index=4))
    assert ["reasoning_effort" in b for b in fake.bodies] == [True, False, False]
    assert all(b["temperature"] == 0.0 for b in fake.bodies)


@pytest.mark.parametrize(
    ("status", "pattern"), [(401, "refused the API key.*OPENAI_API_KEY"), (404, "check the model name 'fake-vlm'")]
)
def test_auth_and_not_found_say_what_to_check(server: HTTPServer, fake: FakeVLM, status: int, pattern: str) -> None:
    fake.queue(fault(status, "nope"))
    with pytest.raises(EndpointError, match=pattern):
        reasoner_for(settings_for(server)).label_transition(transition_request())
    assert len(fake.bodies) == 1


def test_endpoint_errors_are_reasoner_errors_the_pipeline_records() -> None:
    assert issubclass(EndpointError, ReasonerError)


def test_a_missing_key_fails_when_the_reasoner_is_made_not_mid_run(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"no API key: set OPENAI_API_KEY"):
        reasoner_for(LLMSettings())
    (tmp_path / "ab").mkdir()
    assert reasoner_for(LLMSettings(cache_dir=tmp_path, cache_mode="replay")).name == "llm"


def test_openai_itself_needs_a_key() -> None:
    with pytest.raises(ConfigError, match=r"OPENAI_API_KEY.*--base-url"):
        LLMSettings().resolve_api_key({})
    assert LLMSettings(base_url="http://localhost:8000/v1").resolve_api_key({}) == "no-key"
    assert LLMSettings().resolve_api_key({"OPENAI_API_KEY": "sk-1"}) == "sk-1"


def test_the_key_is_sent_as_a_bearer_token(server: HTTPServer, fake: FakeVLM) -> None:
    from nesycr.reasoning.llm.client import ChatClient
    from nesycr.reasoning.llm.endpoint import Endpoint
    from nesycr.reasoning.llm.reasoner import LLMReasoner

    seen: list[str] = []

    def handler(body, request):  # type: ignore[no-untyped-def]
        seen.append(request.headers.get("Authorization", ""))
        return completion(LABEL)

    fake.queue(handler)
    settings = settings_for(server, api_key_env="MY_KEY")
    LLMReasoner(
        settings, endpoint=Endpoint(settings, ChatClient(settings, environ={"MY_KEY": "sk-test"}))
    ).label_transition(transition_request())
    assert seen == ["Bearer sk-test"]


def _dripping(text: str, chunks: int, gap: float):  # type: ignore[no-untyped-def]
    """A valid answer sent in `chunks` pieces `gap` seconds apart: each read succeeds, the whole is slow."""
    import time

    from werkzeug import Response

    body = completion(text).get_data()
    size = -(-len(body) // chunks)

    def pieces():  # type: ignore[no-untyped-def]
        for start in range(0, len(body), size):
            time.sleep(gap)
            yield body[start : start + size]

    return lambda _body, _request: Response(pieces(), content_type="application/json", direct_passthrough=True)


def test_a_server_that_drips_its_body_is_cut_off_at_the_deadline(server: HTTPServer, fake: FakeVLM) -> None:
    import time

    fake.queue(_dripping(LABEL, chunks=15, gap=0.3))
    reasoner = reasoner_for(settings_for(server, timeout_s=1.0, max_retries=0))
    started = time.monotonic()
    with pytest.raises(EndpointError, match=r"deadline of 1 s"):
        reasoner.label_transition(transition_request())
    assert time.monotonic() - started < 3.0, "not the 4.5 s the drip takes: the deadline is for the whole answer"


def test_after_a_cut_off_request_the_next_one_is_served(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue(_dripping(LABEL, chunks=10, gap=0.3), LABEL)
    reasoner = reasoner_for(settings_for(server, timeout_s=1.0, max_retries=1))
    assert reasoner.label_transition(transition_request()).name == "GraspRedCube"


def _raw(body: bytes):  # type: ignore[no-untyped-def]
    from werkzeug import Response

    return lambda _body, _request: Response(body, content_type="application/json")


@pytest.mark.parametrize(
    "body",
    [
        b'{"id": "x", "choices": "nope"}',
        b'{"id": "x", "choices": ["nope"]}',
        b'{"id": "x", "choices": [{"index": 0}]}',
        b'{"id": "x", "choices": [{"index": 0, "message": null}]}',
        b'{"id": "x", "choices": [\xff\xfe]}',
        b"not json at all",
        b"",
    ],
    ids=["choices_a_string", "choice_a_string", "no_message", "null_message", "invalid_utf8", "not_json", "empty"],
)
def test_a_broken_body_is_a_retried_fault_never_a_traceback(server: HTTPServer, fake: FakeVLM, body: bytes) -> None:
    fake.queue(_raw(body), LABEL)
    assert reasoner_for(settings_for(server)).label_transition(transition_request()).name == "GraspRedCube"


def test_token_counts_that_are_not_numbers_count_as_unknown(server: HTTPServer, fake: FakeVLM) -> None:
    answer = json.loads(completion(LABEL).get_data())
    answer["usage"] = {"prompt_tokens": "lots", "completion_tokens": -3}
    fake.queue(_raw(json.dumps(answer).encode()))
    reasoner = reasoner_for(settings_for(server))
    assert reasoner.label_transition(transition_request()).name == "GraspRedCube"
    assert reasoner.usage()["label_transition"].input_tokens == 0


def test_a_cache_dir_that_is_a_file_is_a_clear_error(tmp_path: Path) -> None:
    from nesycr.reasoning.llm.cache import ResponseCache
    from nesycr.reasoning.llm.settings import CacheMode

    target = tmp_path / "a_file"
    target.write_text("x")
    for mode in (CacheMode.READ_WRITE, CacheMode.REPLAY):
        with pytest.raises(ConfigError, match=r"is a file, not a folder"):
            ResponseCache(target, mode)


SURROGATE_JUNK = ["\ud800", '{"name": "Grasp\ud800Cube"}', "```python\nraise ValueError('\udcff')\n```"]


@pytest.mark.parametrize("junk", SURROGATE_JUNK)
def test_an_answer_with_lone_surrogates_is_reasked_never_a_crash(server: HTTPServer, fake: FakeVLM, junk: str) -> None:
    fake.queue(lambda body, request: completion(junk), LABEL)
    reasoner = reasoner_for(settings_for(server))
    assert reasoner.label_transition(transition_request()).name == "GraspRedCube"
    assert reasoner.usage()["label_transition"].reasks == 1
