"""Code policy synthesis: a task specification becomes one program for the target's primitive API.

Shared by NeSyCR and every baseline: whatever produced the specification, the reasoner
gets the same `CodeRequest` (instruction, objects, the full adapted operators, the
target end effector and the text of its API), and its answer is reduced to the one
Python block it contains. Checking and running that program is the policy layer's job,
which sits above this one, so the caller does it.
"""

from __future__ import annotations

import re
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

from nesycr.embodiment import Embodiment
from nesycr.env.api_spec import api_reference as describe_api
from nesycr.errors import ReasonerError
from nesycr.reasoning.protocol import CodeRequest, Image, Reasoner
from nesycr.symbolic.operators import Operator

PYTHON_TAGS = frozenset({"python", "py", "python3"})

_FENCE = re.compile(r"^[ \t]*```[ \t]*([A-Za-z0-9_+.-]*)[^\n]*\n(.*?)^[ \t]*```[ \t]*$", re.MULTILINE | re.DOTALL)


class SpecificationLike(Protocol):
    """What synthesis reads from a task specification: any object with these four fields."""

    @property
    def instruction(self) -> str: ...

    @property
    def embodiment(self) -> Embodiment:
        """The target's end effector: the program is written for its API."""
        ...

    @property
    def objects(self) -> Sequence[str]: ...

    @property
    def procedure(self) -> Sequence[Operator]: ...


@dataclass(frozen=True)
class Program:
    """A policy program and where it came from."""

    source: str
    embodiment: Embodiment
    reasoner: str
    """The name of the reasoner that wrote it."""
    operators: tuple[str, ...]
    """The names of the operators it was written for, in order."""
    answer: str = field(repr=False)
    """The reasoner's whole answer, before the code block was taken out of it."""


def code_request(
    spec: SpecificationLike,
    *,
    api_reference: str | None = None,
    feedback: str = "",
    images: Sequence[Image] = (),
    scene: str = "",
) -> CodeRequest:
    """The request a reasoner answers with code; the API text defaults to the benchmark's for the target."""
    if api_reference is None:
        api_reference = describe_api(spec.embodiment)
    return CodeRequest(
        instruction=spec.instruction,
        objects=tuple(spec.objects),
        embodiment=spec.embodiment,
        procedure=tuple(spec.procedure),
        api_reference=api_reference,
        feedback=feedback,
        images=tuple(images),
        scene=scene,
    )


def synthesise(
    spec: SpecificationLike,
    reasoner: Reasoner,
    *,
    api_reference: str | None = None,
    feedback: str = "",
    images: Sequence[Image] = (),
    scene: str = "",
) -> Program:
    """Ask `reasoner` for the program that carries out `spec` on the target's end effector.

    `feedback` says why a previous program was refused, for a second try; `images` and `scene`
    show the target as the program will find it.
    """
    request = code_request(spec, api_reference=api_reference, feedback=feedback, images=images, scene=scene)
    answer = reasoner.write_code(request)
    if not isinstance(answer, str):
        raise ReasonerError(
            f"reasoner {reasoner.name!r} answered write_code with {type(answer).__name__}, not program text"
        )
    return Program(
        source=extract_code(answer),
        embodiment=request.embodiment,
        reasoner=reasoner.name,
        operators=tuple(op.name for op in request.procedure),
        answer=answer,
    )


def extract_code(answer: str) -> str:
    """The program in an answer: its one Python code block, or the whole answer when it has no block.

    Prose around the block is dropped. Several candidate blocks, an unclosed block or an
    empty answer are errors, because guessing which code was meant would run code nobody
    chose.
    """
    blocks = [(tag.lower(), body) for tag, body in _FENCE.findall(answer)]
    if not blocks:
        if "```" in answer:
            raise ReasonerError(
                "the answer opens a code block that is never closed (was it cut off?); "
                "answer with one complete ```python block"
            )
        code = answer.strip()
        if not code:
            raise ReasonerError("the answer is empty: answer with one ```python block holding the program")
        return code + "\n"
    python = [body for tag, body in blocks if tag in PYTHON_TAGS]
    untagged = [body for tag, body in blocks if not tag]
    candidates = python or untagged
    if len(candidates) != 1:
        tags = ", ".join(tag or "untagged" for tag, _ in blocks)
        what = "no Python block" if not candidates else f"{len(candidates)} candidate blocks"
        raise ReasonerError(
            f"the answer has {what} among its code blocks ({tags}); answer with exactly one ```python block"
        )
    code = textwrap.dedent(candidates[0]).strip()
    if not code:
        raise ReasonerError("the answer's ```python block is empty: put the program inside it")
    return code + "\n"
