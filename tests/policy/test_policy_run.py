"""Legitimate policy programs run in the sandbox and make the expected API calls."""

from __future__ import annotations

import json

import pytest

from nesycr.errors import ConfigError, SandboxError
from nesycr.policy import Limits, PolicyStatus, run_policy
from tests.policy.policy_fake_api import OBJECTS, FakeApi, child_processes

LIMITS = Limits(cpu_seconds=5, wall_seconds=20, memory_mb=128, max_api_calls=100, max_output_bytes=8192)

PICK_AND_PLACE = """
# Pick the cube and put it on the box, reading positions fresh before each move.
def above(pos, height):
    return [pos[0], pos[1], pos[2] + height]

def grasp(name):
    move_to_position(above(get_obj_pos(name), 0.1))
    move_gripper_to(name, depth=0.01)
    close_gripper()

names = get_obj_names()
targets = [n for n in names if n.endswith("cube")]
for name in targets:
    grasp(name)
    box = get_obj_bbox("box")
    size = get_obj_size(name)
    top = box[1][2]
    centre = [(box[0][i] + box[1][i]) / 2 for i in range(3)]
    move_to_position([centre[0], centre[1], top + size[2] / 2 + 0.02])
    open_gripper()
    print(f"placed {name} at {centre[0]:.3f}, {centre[1]:.3f}")
"""


def test_pick_and_place_program_makes_the_expected_calls() -> None:
    api = FakeApi()
    outcome = run_policy(PICK_AND_PLACE, api.mapping(), LIMITS)

    assert outcome.status is PolicyStatus.COMPLETED, outcome.message
    expected = [
        "get_obj_names", "get_obj_pos", "move_to_position", "move_gripper_to", "close_gripper",
        "get_obj_bbox", "get_obj_size", "move_to_position", "open_gripper",
    ]  # fmt: skip
    assert [call.name for call in outcome.api_calls] == expected
    assert api.calls == expected
    assert all(call.ok for call in outcome.api_calls)
    # numpy results arrived as lists, and the arithmetic on them reached the API.
    first_move = outcome.api_calls[2]
    x, y, z = OBJECTS["red_cube"]
    assert first_move.args == ((x, y, pytest.approx(z + 0.1)),)
    assert outcome.api_calls[3].kwargs == (("depth", 0.01),)
    assert api.tool == pytest.approx([0.6, 0.15, 0.55 + 0.02 + 0.02 + 0.02])
    assert outcome.stdout == "placed red_cube at 0.600, 0.150\n"
    assert outcome.api_calls[2].line == 7  # the line inside grasp() that made the call
    assert "move_to_position([0.45, -0.1" in str(first_move)


def test_program_catches_an_embodiment_error_and_switches_to_suction() -> None:
    source = """
try:
    close_gripper()
except EmbodimentError as error:
    print("fallback:", error)
    activate_vacuum()
"""
    api = FakeApi(suction=True)
    outcome = run_policy(source, api.mapping(), LIMITS)

    assert outcome.status is PolicyStatus.COMPLETED, outcome.message
    assert [c.name for c in outcome.api_calls] == ["close_gripper", "activate_vacuum"]
    failed = outcome.failed_calls
    assert len(failed) == 1 and failed[0].error_type == "EmbodimentError"
    assert "suction cup" in failed[0].error
    assert outcome.stdout.startswith("fallback: close_gripper needs the finger gripper")
    assert api.held == "red_cube"


@pytest.mark.parametrize(
    ("handler", "caught"),
    [("EnvError", True), ("NesycrError", True), ("ApiError", True), ("Exception", True), ("KeyError", False)],
)
def test_api_errors_are_caught_by_their_project_and_base_classes(handler: str, caught: bool) -> None:
    source = f"try:\n    get_obj_pos('ghost')\nexcept {handler}:\n    print('caught')\n"
    outcome = run_policy(source, FakeApi().mapping(), LIMITS)
    if caught:
        assert outcome.status is PolicyStatus.COMPLETED and outcome.stdout == "caught\n"
    else:
        assert outcome.status is PolicyStatus.ERROR
        assert "UnknownObjectError: no object named 'ghost'" in outcome.message


def test_builtin_errors_from_the_api_keep_their_builtin_class() -> None:
    source = "try:\n    move_to_position([1.0])\nexcept ValueError as error:\n    print('bad:', error)\n"
    outcome = run_policy(source, FakeApi().mapping(), LIMITS)
    assert outcome.status is PolicyStatus.COMPLETED, outcome.message
    assert outcome.stdout == "bad: move_to_position needs an (x, y, z) position, got [1.0]\n"


def test_uncaught_api_error_ends_the_run_with_its_message_and_line() -> None:
    source = "move_to_position([0.4, 0.0, 0.8])\nclose_gripper()\nopen_gripper()\n"
    api = FakeApi(suction=True)
    outcome = run_policy(source, api.mapping(), LIMITS)

    assert outcome.status is PolicyStatus.ERROR
    assert outcome.line == 2
    assert outcome.message.startswith("line 2: EmbodimentError: close_gripper needs the finger gripper")
    assert outcome.message.endswith("(raised by the API)")
    assert api.calls == ["move_to_position", "close_gripper"]


def test_program_error_reports_its_line() -> None:
    outcome = run_policy("sizes = get_obj_size('box')\nratio = sizes[0] / 0\n", FakeApi().mapping(), LIMITS)
    assert outcome.status is PolicyStatus.ERROR
    assert outcome.message == "line 2: ZeroDivisionError: float division by zero"
    assert "raised by the API" not in outcome.message


def test_program_may_raise_and_catch_its_own_errors() -> None:
    source = """
def check(names):
    if "box" not in names:
        raise RuntimeError("no box")
    return len(names)

count = check(get_obj_names())
try:
    check(["floor"])
except RuntimeError as error:
    print(count, error)
"""
    outcome = run_policy(source, FakeApi().mapping(), LIMITS)
    assert outcome.status is PolicyStatus.COMPLETED, outcome.message
    assert outcome.stdout == "3 no box\n"


def test_set_iteration_is_the_same_on_every_run() -> None:
    source = "print(list({'red_cube', 'box', 'floor', 'blue_cube', 'lid', 'drawer'}))"
    first = run_policy(source, {}, LIMITS)
    second = run_policy(source, {}, LIMITS)
    assert first.status is PolicyStatus.COMPLETED
    assert first.stdout == second.stdout


def test_slow_api_calls_get_their_allowance_on_the_wall_clock() -> None:
    limits = Limits(cpu_seconds=5, wall_seconds=1.2, api_call_allowance_seconds=1.0, memory_mb=128)
    outcome = run_policy("for i in range(4):\n    slow(0.4)\n", FakeApi().mapping(), limits)
    assert outcome.status is PolicyStatus.COMPLETED, outcome.message
    assert outcome.wall_seconds > limits.wall_seconds
    assert outcome.cpu_seconds < 1.0  # the sleeping happened in the parent, not in the worker


def test_outcome_serialises_to_json() -> None:
    outcome = run_policy(PICK_AND_PLACE, FakeApi().mapping(), LIMITS)
    record = json.loads(json.dumps(outcome.to_dict()))
    assert record["status"] == "completed"
    assert record["api_calls"][2]["name"] == "move_to_position"
    assert record["api_calls"][4]["result"] is None
    assert record["api_calls"][5]["result"][0] == pytest.approx([0.58, 0.13, 0.53])


def test_api_value_that_cannot_cross_the_boundary_is_a_sandbox_error() -> None:
    with pytest.raises(SandboxError, match="returned by API function 'bad_value' is a object"):
        run_policy("bad_value()", FakeApi().mapping(), LIMITS)
    assert child_processes() == []


def test_api_entries_must_be_functions() -> None:
    with pytest.raises(SandboxError, match="API entry 'speed' is a float"):
        run_policy("x = 1", {"speed": 0.5}, LIMITS)  # type: ignore[dict-item]


def test_rejected_program_never_reaches_the_api() -> None:
    api = FakeApi()
    outcome = run_policy("get_obj_names()\nimport os\n", api.mapping(), LIMITS)
    assert outcome.status is PolicyStatus.REJECTED
    assert outcome.line == 2 and "imports are not allowed" in outcome.message
    assert api.calls == []


def test_empty_program_completes_without_calls() -> None:
    outcome = run_policy("# nothing to do\n", FakeApi().mapping(), LIMITS)
    assert outcome.status is PolicyStatus.COMPLETED and outcome.api_calls == ()


def test_limits_are_validated() -> None:
    with pytest.raises(ConfigError, match="cpu_seconds=0"):
        Limits(cpu_seconds=0)
    with pytest.raises(ConfigError, match="memory_mb=8"):
        Limits(memory_mb=8)
    with pytest.raises(ConfigError, match="api_call_allowance_seconds"):
        Limits(api_call_allowance_seconds=-1)
