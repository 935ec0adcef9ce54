"""The reasoner protocol: one method per pipeline stage that needs commonsense.

NeSyCR's neural half is whatever implements this protocol: the offline reasoner (the
default, deterministic, no network) or a VLM behind an OpenAI-compatible endpoint. The
pipeline passes everything a stage may look at in one frozen request; a reasoner takes
what it can use (the VLM the images, the offline reasoner the symbolic states) and never
reaches around the request for more.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol, TypeVar, runtime_checkable

from nesycr.embodiment import Embodiment
from nesycr.symbolic.atoms import Atom, Literal, State
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.patch import Patch
from nesycr.symbolic.predicates import PredicateSet


@dataclass(frozen=True)
class Image:
    """One rendered view, as PNG bytes, with the caption a VLM sees beside it."""

    caption: str
    png: bytes = field(repr=False)


@dataclass(frozen=True)
class TransitionRequest:
    """Name the action that turned `before` into `after` (symbolic dynamics reconstruction)."""

    index: int
    instruction: str
    objects: tuple[str, ...]
    predicates: PredicateSet
    before: State
    after: State
    images: tuple[Image, ...] = ()
    feedback: str = ""
    """Why the previous answer for this transition was refused; empty on the first try."""
    demonstration: tuple[State, ...] = ()
    """Every (change-bearing) state of the demonstration in order, for context; may be empty."""
    views: tuple[tuple[Image, ...], ...] = ()
    """Each state of `demonstration`'s views, captioned as recorded, so a reasoner may label
    several steps in one request; empty when there are none or no demonstration."""
    refused: tuple[Operator, ...] = ()
    """Operators named for this transition before that the code writer could not realise: answer
    with one that the robot's own action brings about (leave out what merely settled or was
    brushed), or fail when the step shows no action of the robot at all."""

    @property
    def added(self) -> frozenset[Atom]:
        return self.after - self.before

    @property
    def removed(self) -> frozenset[Atom]:
        return self.before - self.after


@dataclass(frozen=True)
class ObservationRequest:
    """Translate a scene into a symbolic state over the given predicates and objects.

    `reference_state` is the simulator observer's state where the pipeline runs with the
    privileged observer (as the paper's benchmark does); a VLM reasoner may ignore it.
    """

    purpose: str
    instruction: str
    objects: tuple[str, ...]
    predicates: PredicateSet
    images: tuple[Image, ...] = ()
    reference_state: State | None = None
    context: str = ""
    feedback: str = ""


@dataclass(frozen=True)
class GoalRequest:
    """Propose the goal literals of a demonstrated task, or keep the default (return None)."""

    instruction: str
    objects: tuple[str, ...]
    predicates: PredicateSet
    states: tuple[State, ...]
    operators: tuple[Operator, ...]
    default_goal: tuple[Literal, ...]


APPLIED = "applied"
"""How the verdict of a patch that was applied begins (the rest says where the plan fails next)."""


@dataclass(frozen=True)
class PatchAttempt:
    """A previous proposal for the same adaptation and what became of it."""

    patch: Patch | None
    verdict: str

    @property
    def applied(self) -> bool:
        return self.verdict.startswith(APPLIED)


@dataclass(frozen=True)
class PatchRequest:
    """Repair the procedure at its first inconsistent action (counterfactual exploration)."""

    instruction: str
    objects: tuple[str, ...]
    predicates: PredicateSet
    embodiment: Embodiment
    executed: tuple[Operator, ...]
    failing: Operator | None
    remaining: tuple[Operator, ...]
    state: State
    violated: tuple[Literal, ...]
    goal: tuple[Literal, ...]
    unmet_goal: tuple[Literal, ...]
    demonstration: tuple[Operator, ...] = ()
    """The demonstrated operators, as a source of action kinds the reasoner may reuse."""
    history: tuple[PatchAttempt, ...] = ()
    images: tuple[Image, ...] = ()
    states: tuple[State, ...] = ()
    """The rollout's states: before each executed action, then `state`; empty when unknown."""


@dataclass(frozen=True)
class CodeRequest:
    """Write one Python program for the adapted procedure against the target's primitive API."""

    instruction: str
    objects: tuple[str, ...]
    embodiment: Embodiment
    procedure: tuple[Operator, ...]
    api_reference: str
    feedback: str = ""
    images: tuple[Image, ...] = ()
    """The target scene's views, as the program will find it."""
    scene: str = ""
    """Geometry the API does not give and the program must decide on: how lids and drawers move."""


@dataclass(frozen=True)
class DomainRequest:
    """Propose the planning domain a classical planner searches in the target (LLM-DM).

    `refinement` 0 asks for the first domain; a later one refines `previous`, which found
    no plan for the reason in `failure` (the planner's own words).
    """

    instruction: str
    objects: tuple[str, ...]
    predicates: PredicateSet
    embodiment: Embodiment
    demonstration: tuple[Operator, ...]
    state: State
    """The target's initial state, as the problem will state it."""
    goal: tuple[Literal, ...]
    refinement: int = 0
    previous: tuple[Operator, ...] = ()
    failure: str = ""
    images: tuple[Image, ...] = ()


@dataclass(frozen=True)
class Question:
    """One free-form stage of a baseline: the prompt file, the values its placeholders name, the views.

    The baselines of the paper (Demo2Code, GPT4V-Robotics, Critic-V, MoReVQA, Statler and
    LLM-DM's VLM stages) ask for prose, numbered plans, JSON and PDDL rather than the typed
    values of NeSyCR's stages; the method that asks reads the answer, and the reasoner's
    re-ask loop sends a reading error back to the model like any other.
    """

    prompt: str
    """The prompt file's name, which is also the stage its usage is counted under."""
    values: tuple[tuple[str, str], ...]
    images: tuple[Image, ...] = ()


T = TypeVar("T")


@runtime_checkable
class Questioner(Protocol):
    """A reasoner that answers free-form questions (a VLM; the offline reasoner does not)."""

    def ask(self, question: Question, read: Callable[[str], T]) -> T:
        """The answer, as `read` makes it of the text; `read` raises `AnswerError` to have it re-asked."""
        ...


def answers_questions(reasoner: object) -> bool:
    """Whether `reasoner` answers free-form questions; a wrapper (the bench's timing one) says for its inner one."""
    return isinstance(reasoner, Questioner) and bool(getattr(reasoner, "answers_questions", True))


@dataclass(frozen=True)
class StageUsage:
    """What one stage cost: calls, tokens, seconds, and re-asks after unparsable answers."""

    calls: int = 0
    input_tokens: int = 0
    output_tokens: int = 0
    seconds: float = 0.0
    reasks: int = 0
    failures: int = 0
    cached: int = 0
    """Answers served from a response cache (included in `calls`)."""
    retries: int = 0
    """Transport retries after server faults (429, 5xx, timeouts, dropped connections)."""

    def __add__(self, other: StageUsage) -> StageUsage:
        return StageUsage(
            self.calls + other.calls,
            self.input_tokens + other.input_tokens,
            self.output_tokens + other.output_tokens,
            self.seconds + other.seconds,
            self.reasks + other.reasks,
            self.failures + other.failures,
            self.cached + other.cached,
            self.retries + other.retries,
        )


@runtime_checkable
class Reasoner(Protocol):
    """The neural side of NeSyCR, one method per stage.

    A stage that cannot produce a usable answer raises `nesycr.errors.ReasonerError`
    with the reason; the pipeline records it and, where the algorithm allows, retries.
    """

    name: str

    @property
    def reads_images(self) -> bool:
        """Whether the reasoner looks at the views; the caller renders them only for one that does."""
        ...

    def label_transition(self, request: TransitionRequest) -> Operator: ...

    def translate_observation(self, request: ObservationRequest) -> State: ...

    def propose_goal(self, request: GoalRequest) -> tuple[Literal, ...] | None: ...

    def propose_patch(self, request: PatchRequest) -> Patch: ...

    def write_code(self, request: CodeRequest) -> str: ...

    def usage(self) -> Mapping[str, StageUsage]:
        """Cumulative usage per stage name since the reasoner was made."""
        ...


@runtime_checkable
class DomainModeller(Protocol):
    """A reasoner that can also propose planning domains (what LLM-DM asks of it)."""

    def propose_domain(self, request: DomainRequest) -> tuple[Operator, ...]:
        """The actions the planner may use, ground over the request's objects, each named uniquely."""
        ...


STAGES: Sequence[str] = (
    "label_transition",
    "translate_observation",
    "propose_goal",
    "propose_patch",
    "write_code",
)
