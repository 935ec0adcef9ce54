"""Requests, well-formed answers and a reasoner wired to a local fake server, for the LLM tests."""

from __future__ import annotations

import struct
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from pytest_httpserver import HTTPServer

from nesycr.embodiment import Embodiment
from nesycr.reasoning.llm.client import ChatClient
from nesycr.reasoning.llm.endpoint import Endpoint
from nesycr.reasoning.llm.rate_limit import RateLimit
from nesycr.reasoning.llm.reasoner import LLMReasoner
from nesycr.reasoning.llm.settings import LLMSettings
from nesycr.reasoning.protocol import (
    CodeRequest,
    GoalRequest,
    Image,
    ObservationRequest,
    PatchRequest,
    TransitionRequest,
)
from nesycr.symbolic.atoms import State
from nesycr.symbolic.predicates import DEFAULT_PREDICATES
from nesycr.symbolic.text import parse_literal, parse_operators, parse_state

OBJECTS = ("floor", "toy_box", "red_cube", "blue_cube")
PNG = b"\x89PNG\r\n\x1a\n" + bytes(range(64))

BEFORE = parse_state(
    """- (FingerGripper)
- (GripperOpen)
- (GripperSurrounding red_cube)
- (OnTopOf red_cube floor)
- (OnTopOf blue_cube floor)
- (OnTopOf toy_box floor)"""
)
AFTER = (BEFORE - parse_state("- (GripperOpen)\n- (GripperSurrounding red_cube)")) | parse_state(
    "- (GripperClosed)\n- (GripperHolding red_cube)"
)

PROCEDURE = parse_operators(
    """ApproachRedCube
- Preconditions:
\t(GripperOpen)
\t(not (OnTopOf blue_cube red_cube))
- Effects:
\t(GripperSurrounding red_cube)

GraspRedCube
- Preconditions:
\t(GripperSurrounding red_cube)
\t(GripperOpen)
- Effects:
\t(GripperHolding red_cube)
\t(GripperClosed)
\t(not (GripperOpen))
\t(not (GripperSurrounding red_cube))

MoveRedCubeOverToyBox
- Preconditions:
\t(GripperHolding red_cube)
- Effects:
\t(OverOf red_cube toy_box)
\t(not (OnTopOf red_cube floor))"""
)
STACKED = parse_state(
    """- (FingerGripper)
- (GripperOpen)
- (OnTopOf blue_cube red_cube)
- (OnTopOf red_cube floor)
- (OnTopOf toy_box floor)"""
)


def atoms(*text: str) -> State:
    return parse_state("\n".join(f"- {t}" for t in text))


# a four-step demonstration: approach, grasp, carry over the box and drop the red cube into it
S0 = atoms("(FingerGripper)", "(GripperOpen)", "(OnTopOf red_cube floor)", "(OnTopOf toy_box floor)")
S1 = S0 | atoms("(GripperSurrounding red_cube)")
S2 = (S1 - atoms("(GripperOpen)", "(GripperSurrounding red_cube)")) | atoms(
    "(GripperClosed)", "(GripperHolding red_cube)"
)
S3 = (S2 - atoms("(OnTopOf red_cube floor)")) | atoms("(OverOf red_cube toy_box)")
S4 = (S3 - atoms("(OverOf red_cube toy_box)", "(GripperHolding red_cube)", "(GripperClosed)")) | atoms(
    "(InsideOf red_cube toy_box)", "(GripperOpen)"
)


def png_of_size(width: int, height: int) -> bytes:
    """A PNG header of the given size, all a size reader looks at."""
    chunk = b"IHDR" + struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + chunk + struct.pack(">I", zlib.crc32(chunk))


def transition_request(**changes: Any) -> TransitionRequest:
    values: dict[str, Any] = dict(
        index=2,
        instruction="Put the cube blocks into the box.",
        objects=OBJECTS,
        predicates=DEFAULT_PREDICATES,
        before=BEFORE,
        after=AFTER,
        images=(Image("top view, before", PNG), Image("top view, after", PNG[::-1])),
    )
    values.update(changes)
    return TransitionRequest(**values)


def observation_request(**changes: Any) -> ObservationRequest:
    values: dict[str, Any] = dict(
        purpose="counterfactual initial state of the target",
        instruction="Put the cube blocks into the box.",
        objects=OBJECTS,
        predicates=DEFAULT_PREDICATES,
        images=(Image("front view", PNG),),
        reference_state=STACKED,
    )
    values.update(changes)
    return ObservationRequest(**values)


def goal_request() -> GoalRequest:
    return GoalRequest(
        instruction="Put the cube blocks into the box.",
        objects=OBJECTS,
        predicates=DEFAULT_PREDICATES,
        states=(BEFORE, AFTER),
        operators=PROCEDURE,
        default_goal=(parse_literal("(InsideOf red_cube toy_box)"),),
    )


def patch_request(**changes: Any) -> PatchRequest:
    values: dict[str, Any] = dict(
        instruction="Put the cube blocks into the box.",
        objects=OBJECTS,
        predicates=DEFAULT_PREDICATES,
        embodiment=Embodiment.GRIPPER,
        executed=(),
        failing=PROCEDURE[0],
        remaining=PROCEDURE[1:],
        state=STACKED,
        violated=(parse_literal("(not (OnTopOf blue_cube red_cube))"),),
        goal=(parse_literal("(InsideOf red_cube toy_box)"),),
        unmet_goal=(parse_literal("(InsideOf red_cube toy_box)"),),
        demonstration=PROCEDURE,
    )
    values.update(changes)
    return PatchRequest(**values)


def code_request() -> CodeRequest:
    return CodeRequest(
        instruction="Put the cube blocks into the box.",
        objects=OBJECTS,
        embodiment=Embodiment.GRIPPER,
        procedure=PROCEDURE,
        api_reference="move_gripper_to(obj_name, depth=0.01): move the tool to the object.\n"
        "close_gripper(): close the fingers.",
    )


GOOD = {
    "label_transition": """Rationale:
The fingers closed around the red cube, so the robot grasped it.
Action:
- GraspRedCube
Preconditions:
- (GripperSurrounding red_cube)
- (GripperOpen)
Effects:
- (GripperHolding red_cube)
- (GripperClosed)
- (not (GripperOpen))
- (not (GripperSurrounding red_cube))
""",
    "translate_observation": """Rationale:
The blue cube sits on the red cube.
State:
- (FingerGripper)
- (GripperOpen)
- (OnTopOf blue_cube red_cube)
- (OnTopOf red_cube floor)
- (OnTopOf toy_box floor)
""",
    "propose_goal": "Rationale:\nIt matches.\nGoal:\nkeep\n",
    "propose_patch": """A missing prerequisite: the blue cube must be moved off the red cube first.

<<<<<<< SEARCH
ApproachRedCube
- Preconditions:
\t(GripperOpen)
\t(not (OnTopOf blue_cube red_cube))
- Effects:
\t(GripperSurrounding red_cube)
=======
ClearBlueCubeOffRedCube
- Preconditions:
\t(GripperOpen)
\t(OnTopOf blue_cube red_cube)
- Effects:
\t(OnTopOf blue_cube floor)
\t(not (OnTopOf blue_cube red_cube))

ApproachRedCube
- Preconditions:
\t(GripperOpen)
\t(not (OnTopOf blue_cube red_cube))
- Effects:
\t(GripperSurrounding red_cube)
>>>>>>> REPLACE
""",
    "write_code": "```python\nmove_gripper_to('red_cube', depth=0.015)\nclose_gripper()\n```\n",
}


def settings_for(server: HTTPServer, **changes: Any) -> LLMSettings:
    values: dict[str, Any] = dict(
        model="fake-vlm",
        base_url=server.url_for("/v1"),
        timeout_s=5.0,
        connect_timeout_s=2.0,
        max_retries=2,
        backoff_s=0.5,
        output_mode="text",
    )
    values.update(changes)
    return LLMSettings(**values)


def reasoner_for(settings: LLMSettings, sleeps: list[float] | None = None) -> LLMReasoner:
    """A reasoner whose backoff waits are recorded instead of slept, on a clock the waits move on."""
    record = sleeps if sleeps is not None else []
    now = [0.0]

    def sleep(seconds: float) -> None:
        record.append(seconds)
        now[0] += seconds

    limit = RateLimit(None, max_rpm=settings.max_rpm, max_tpm=settings.max_tpm, clock=lambda: now[0], sleep=sleep)
    client = ChatClient(settings, environ={}, sleep=sleep, limit=limit)
    return LLMReasoner(settings, endpoint=Endpoint(settings, client))


@contextmanager
def running_server() -> Iterator[HTTPServer]:
    server = HTTPServer(host="127.0.0.1", threaded=True)
    server.start()
    try:
        yield server
    finally:
        server.clear()
        if server.is_running():
            server.stop()


def cache_files(folder: Path) -> list[Path]:
    return sorted(folder.glob("??/*.json"))
