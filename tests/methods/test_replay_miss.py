"""A replay miss ends the run at once: asking again cannot turn a miss into a hit."""

from __future__ import annotations

import pytest

from nesycr.errors import ReplayMissError
from nesycr.methods.world_model import build_world_model
from nesycr.symbolic import Atom


class MissingFromCache:
    name = "replaying"

    def __init__(self) -> None:
        self.calls = 0

    def label_transition(self, request: object) -> None:
        self.calls += 1
        raise ReplayMissError("no cached answer for label_transition (key 1234)")


def test_a_replay_miss_is_not_re_asked() -> None:
    before = frozenset({Atom("GripperOpen"), Atom("OnTopOf", ("cube", "floor"))})
    after = frozenset({Atom("GripperOpen"), Atom("GripperSurrounding", ("cube",)), Atom("OnTopOf", ("cube", "floor"))})
    reasoner = MissingFromCache()
    with pytest.raises(ReplayMissError, match="no cached answer"):
        build_world_model((before, after), ("cube", "floor"), "pick the cube", reasoner, max_tries=3)  # type: ignore[arg-type]
    assert reasoner.calls == 1
