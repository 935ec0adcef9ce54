"""Code synthesis: the request a reasoner gets, and the one program taken out of its answer."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.api_spec import api_reference, primitives_for
from nesycr.errors import ReasonerError
from nesycr.methods.specification import TaskSpecification
from nesycr.methods.synthesis import Program, code_request, extract_code, synthesise
from nesycr.policy.check import check_program
from nesycr.reasoning.offline import OfflineReasoner
from nesycr.reasoning.protocol import CodeRequest, StageUsage
from nesycr.symbolic import Atom, Literal, Operator

APPROACH = Operator(
    "ApproachRedCube", (Literal(Atom("VacuumInactive")),), (Literal(Atom("VacuumAligned", ("red_cube",))),)
)
ATTACH = Operator(
    "AttachRedCube",
    (Literal(Atom("VacuumAligned", ("red_cube",))),),
    (
        Literal(Atom("VacuumAttached", ("red_cube",))),
        Literal(Atom("VacuumActive")),
        Literal(Atom("VacuumInactive"), False),
        Literal(Atom("VacuumAligned", ("red_cube",)), False),
    ),
)
SPEC = TaskSpecification(
    instruction="put the cube blocks into the box",
    objects=("floor", "toy_box", "red_cube"),
    embodiment=Embodiment.SUCTION,
    procedure=(APPROACH, ATTACH),
)


class Scripted:
    """A reasoner whose code answer is fixed; it keeps the requests it was sent."""

    name = "scripted"

    def __init__(self, answer: object) -> None:
        self.answer = answer
        self.requests: list[CodeRequest] = []

    def write_code(self, request: CodeRequest) -> object:
        self.requests.append(request)
        return self.answer

    def usage(self) -> Mapping[str, StageUsage]:
        return {}


def test_the_request_carries_the_full_operators_and_the_target_api() -> None:
    reasoner = Scripted("activate_vacuum()\n")
    program = synthesise(SPEC, reasoner, feedback="the last program was refused")  # type: ignore[arg-type]
    (request,) = reasoner.requests
    assert request.procedure == (APPROACH, ATTACH)
    assert request.objects == SPEC.objects and request.instruction == SPEC.instruction
    assert request.embodiment is Embodiment.SUCTION
    assert request.api_reference == api_reference(Embodiment.SUCTION)
    assert "def activate_vacuum" in request.api_reference and "def close_gripper" not in request.api_reference
    assert request.feedback == "the last program was refused"
    assert program == Program(
        source="activate_vacuum()\n",
        embodiment=Embodiment.SUCTION,
        reasoner="scripted",
        operators=("ApproachRedCube", "AttachRedCube"),
        answer="activate_vacuum()\n",
    )


def test_a_custom_api_text_replaces_the_benchmark_one() -> None:
    request = code_request(SPEC, api_reference="def wave() -> None: ...")
    assert request.api_reference == "def wave() -> None: ..."
    assert request.embodiment is Embodiment.SUCTION


def test_the_offline_writer_answers_with_a_program_the_sandbox_accepts() -> None:
    program = synthesise(SPEC, OfflineReasoner())
    assert program.reasoner == "offline"
    allowed = {p.name for p in primitives_for(Embodiment.SUCTION)}
    checked = check_program(program.source, allowed)
    assert checked.called_api == {"move_gripper_to", "activate_vacuum"}
    assert program.source.index("move_gripper_to") < program.source.index("activate_vacuum()")


ANSWER = """I will pick the cube first.

```python
move_gripper_to("red_cube", depth=0.0)
activate_vacuum()
```

This uses only the given functions."""


def test_prose_around_the_python_block_is_dropped() -> None:
    program = synthesise(SPEC, Scripted(ANSWER))  # type: ignore[arg-type]
    assert program.source == 'move_gripper_to("red_cube", depth=0.0)\nactivate_vacuum()\n'
    assert program.answer == ANSWER


@pytest.mark.parametrize(
    ("answer", "code"),
    [
        ("```\nx = 1\n```", "x = 1\n"),
        ("```py\nx = 1\n```", "x = 1\n"),
        ("  ```python\n  if True:\n      x = 1\n  ```", "if True:\n    x = 1\n"),
        ("Here:\n```text\nnotes\n```\n```python\nx = 1\n```", "x = 1\n"),
        ("x = 1\ny = x ** 2\n\n", "x = 1\ny = x ** 2\n"),
    ],
    ids=["untagged", "py", "indented", "python-among-others", "bare"],
)
def test_the_code_block_is_found(answer: str, code: str) -> None:
    assert extract_code(answer) == code


@pytest.mark.parametrize(
    ("answer", "why"),
    [
        ("```python\nx = 1\n```\nor\n```python\nx = 2\n```", "2 candidate blocks"),
        ("```bash\nls\n```", "no Python block"),
        ("```python\nx = 1\n", "never closed"),
        ("   \n", "empty"),
        ("```python\n\n```", "empty"),
    ],
    ids=["two-python", "no-python", "unclosed", "empty-answer", "empty-block"],
)
def test_an_answer_without_exactly_one_program_is_refused(answer: str, why: str) -> None:
    with pytest.raises(ReasonerError, match=why):
        extract_code(answer)


def test_an_answer_that_is_not_text_is_refused() -> None:
    with pytest.raises(ReasonerError, match=r"scripted.*NoneType"):
        synthesise(SPEC, Scripted(None))  # type: ignore[arg-type]


def test_the_program_is_written_for_the_specifications_end_effector() -> None:
    reasoner = Scripted("close_gripper()\n")
    program = synthesise(replace(SPEC, embodiment=Embodiment.GRIPPER), reasoner)  # type: ignore[arg-type]
    (request,) = reasoner.requests
    assert request.embodiment is program.embodiment is Embodiment.GRIPPER
    assert "def close_gripper" in request.api_reference and "def activate_vacuum" not in request.api_reference
