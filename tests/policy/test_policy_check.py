"""The static check: what a policy may write, and how a refusal names the offence."""

from __future__ import annotations

import pytest

from nesycr.errors import PolicyRejected, SandboxError
from nesycr.policy import SAFE_BUILTINS, SAFE_METHODS, check_program, describe_rules

API = ("get_obj_pos", "get_obj_names", "move_to_position", "close_gripper", "activate_vacuum")

ALLOWED = """
names = get_obj_names()
cubes = sorted(n for n in names if n.startswith("cube") and "__" not in n)
offsets = {"above": 0.1, "inside": -0.02}
positions = {n: get_obj_pos(n) for n in cubes}
note = "strings may mention __class__ and __import__ as data"
count = 0
while True:
    count += 1
    if count > 3:
        break
    if count == 2:
        continue
for index, (name, pos) in enumerate(positions.items()):
    x, y, z = pos[:3]
    target = [x + 0.01 * index, y, z + offsets.get("above", 0.0)]
    if (height := target[2]) > 1.5 or not isinstance(height, float):
        target[2] = min(max(height, 0.6), 1.5)
    move_to_position(target)
    print(f"{name}: {target[0]:.3f} {target!r}")
summary = ", ".join(str(round(abs(v), 2)) for v in [1.234, -2.5])
parts = summary.split(", ")
parts.append("end")
squares = [i ** 2 for i in range(5)][1:-1]
del squares[0]

def retry(function_name, *args, attempts=2):
    for attempt in range(attempts):
        try:
            if function_name == "close":
                return close_gripper()
            return activate_vacuum()
        except EmbodimentError:
            pass
        except (ValueError, ApiError) as error:
            raise RuntimeError("gave up") from error
    assert attempts > 0, "no attempts"

retry("close")
"""


def test_a_realistic_program_passes_and_is_described() -> None:
    checked = check_program(ALLOWED, API)
    assert checked.called_api == {
        "get_obj_names",
        "get_obj_pos",
        "move_to_position",
        "close_gripper",
        "activate_vacuum",
    }
    assert checked.functions == {"retry"}
    assert checked.api_names == frozenset(API)
    assert checked.source == ALLOWED


@pytest.mark.parametrize(
    ("source", "line", "column", "code", "says"),
    [
        ("x = 1\ny = x.__class__\n", 2, 5, "x.__class__", "'__class__' starts with '_'"),
        ("p = get_obj_pos('a')\nq = np.array(p)\n", 2, 5, "np", "numpy, math and the rest are refused"),
        ("x = 1\nx.real\n", 2, 1, "x.real", "only method calls"),
        ("'{}'.format(1)", 1, 1, "'{}'.format", "method 'format' is not allowed"),
        ("import math", 1, 1, "import math", "imports are not allowed"),
        ("x = undefined_thing + 1", 1, 5, "undefined_thing", "unknown name 'undefined_thing'"),
        ("x = 1\nx()", 2, 1, "x()", "calls may go only to API functions"),
        ("get_obj_pos(\n", 1, 12, "get_obj_pos(", "does not parse"),
    ],
)
def test_a_refusal_names_line_column_and_code(source: str, line: int, column: int, code: str, says: str) -> None:
    with pytest.raises(PolicyRejected) as caught:
        check_program(source, API)
    rejection = caught.value
    assert (rejection.line, rejection.column, rejection.code) == (line, column, code)
    assert says in rejection.reason
    assert str(rejection).startswith(f"line {line}, column {column}: ")


def test_the_first_offence_in_the_text_is_reported() -> None:
    with pytest.raises(PolicyRejected) as caught:
        check_program("ok = 1\nbad = ().__class__\nimport os\n", API)
    assert caught.value.line == 3  # refused statements (import) are named before lesser offences


def test_names_are_known_from_any_binding_site() -> None:
    source = (
        "def f(a, *rest, **named):\n    return [a, rest, named]\ntry:\n    f(1)\nexcept Exception as e:\n    print(e)\n"
    )
    assert check_program(source, API).functions == {"f"}


def test_an_api_name_must_not_collide_with_a_builtin() -> None:
    with pytest.raises(SandboxError, match="'print' collides"):
        check_program("print(1)", ["print"])
    with pytest.raises(SandboxError, match="'_hidden' must be an identifier"):
        check_program("x = 1", ["_hidden"])


def test_source_size_limit() -> None:
    with pytest.raises(PolicyRejected, match="more than the limit of 10"):
        check_program("x = 1 + 2 + 3", API, max_chars=10)


def test_dangerous_builtins_are_not_in_the_safe_set() -> None:
    for name in ("getattr", "setattr", "type", "vars", "globals", "open", "eval", "exec", "compile", "format"):
        assert name not in SAFE_BUILTINS


def test_the_rules_text_states_what_the_check_enforces() -> None:
    text = describe_rules()
    assert all(name in text for name in SAFE_BUILTINS | SAFE_METHODS)
    assert "numpy" in text and "ApiError" in text
    check_program("p = get_obj_pos('a')\nq = [p[0], p[1], p[2] + 0.05]\nd = q[2] ** 0.5\n", API)
