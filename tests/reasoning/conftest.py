"""Shared fixtures of the VLM-reasoner tests: one local server per module, a fresh fake model per test."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from pytest_httpserver import HTTPServer

from tests.reasoning.llm_fake_server import FakeVLM
from tests.reasoning.llm_testkit import running_server


@pytest.fixture(scope="module")
def server() -> Iterator[HTTPServer]:
    with running_server() as running:
        yield running


@pytest.fixture
def fake(server: HTTPServer) -> Iterator[FakeVLM]:
    server.clear()
    yield FakeVLM().install(server)
    server.clear()
