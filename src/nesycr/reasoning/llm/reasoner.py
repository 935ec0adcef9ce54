"""`LLMReasoner`: the Reasoner protocol answered by a vision-language model.

Each stage renders its prompt file, asks the endpoint (cache, then server), and parses
the answer into the protocol's typed value. An answer that does not parse or names what
does not exist is sent back with the exact problem, up to `max_reasks` times; after that
the stage fails with `AnswerError`, and a server that cannot answer fails it with
`EndpointError`. Both are `ReasonerError`s the pipeline records. Every answer's tokens,
seconds, re-asks, retries and cache hits are added to that stage's `StageUsage`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import TypeVar

from nesycr.errors import (
    UNRECOVERABLE,
    AnswerError,
    NoRobotAction,
    OperatorRefused,
    ParseError,
    ReasonerError,
    SymbolicError,
)
from nesycr.reasoning.llm import stages
from nesycr.reasoning.llm.answer_text import json_object, looks_like_json
from nesycr.reasoning.llm.endpoint import Endpoint
from nesycr.reasoning.llm.parsing import (
    CodeRefusal,
    NoAction,
    parse_code,
    parse_goal,
    parse_patch,
    parse_state,
    parse_transition,
    parse_transitions,
)
from nesycr.reasoning.llm.prompts import COMMON, PromptBook
from nesycr.reasoning.llm.request import ChatReply, Message, text_message, transcript, user_message
from nesycr.reasoning.llm.schemas import (
    Answer,
    CodeAnswer,
    GoalAnswer,
    PatchAnswer,
    StateAnswer,
    TextAnswer,
    TransitionAnswer,
    TransitionsAnswer,
    field_guide,
    strict_schema,
    validate,
)
from nesycr.reasoning.llm.settings import LLMSettings, OutputMode
from nesycr.reasoning.llm.vocabulary import Vocabulary
from nesycr.reasoning.protocol import (
    STAGES,
    CodeRequest,
    GoalRequest,
    Image,
    ObservationRequest,
    PatchRequest,
    Question,
    StageUsage,
    TransitionRequest,
)
from nesycr.symbolic.atoms import Literal, State
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.patch import Patch

T = TypeVar("T")
LITERAL_ANSWERS = (TransitionAnswer, TransitionsAnswer, StateAnswer, GoalAnswer)
ANSWER_PROBLEMS = (AnswerError, ParseError, SymbolicError)
ECHO_LIMIT = 8000
"""How much of a refused answer is repeated back to the model on a re-ask."""


@dataclass(frozen=True)
class CallRecord:
    """One answer obtained for a stage: what it cost and whether it was usable."""

    stage: str
    attempt: int
    input_tokens: int
    output_tokens: int
    seconds: float
    cached: bool
    retries: int
    problem: str = ""
    """Why the answer was refused; empty when it was used."""
    prompt: str = ""
    """The messages sent, as text, each image shown by its caption (the episode page prints them)."""
    answer: str = ""


class LLMReasoner:
    """NeSyCR's neural side behind any OpenAI-compatible chat endpoint."""

    name = "llm"

    def __init__(self, settings: LLMSettings, *, endpoint: Endpoint | None = None) -> None:
        self.settings = settings
        self.endpoint = endpoint if endpoint is not None else Endpoint(settings)
        self.prompts = PromptBook()
        self._usage: dict[str, StageUsage] = {stage: StageUsage() for stage in STAGES}
        self._records: list[CallRecord] = []
        self._labels: dict[tuple[object, ...], Operator | NoAction] = {}
        """Labels a batch answered ahead of the world model's asking for them, by step."""
        self._batching = True
        """False once a batch of labels could not be used: every later label request is one step's."""

    @property
    def reads_images(self) -> bool:
        """Whether the episode renders views for it: not for a text-only model (`images` off)."""
        return self.settings.images

    # ------------------------------------------------------------ the protocol

    def label_transition(self, request: TransitionRequest) -> Operator:
        """The step's operator; `NoRobotAction` when the model says the robot did not cause its changes.

        A first ask labels up to `label_batch` steps in one request (up to the first step already
        labelled) and keeps the later steps' labels for when the world model asks for them; a
        re-ask (with a verdict or a refusal) is one step's. A batch that cannot be used (cut off,
        too large for the server, never well formed) ends batching for this reasoner: the step is
        asked alone at once, and so is every later one.
        """
        first_ask = not request.feedback.strip() and not request.refused
        answer = self._labels.pop(_label_key(request, request.before, request.after), None) if first_ask else None
        demo = request.demonstration
        steps = stages.label_steps(request, self.settings.label_batch if self._batching else 1)
        known = [k for k in steps[1:] if _label_key(request, demo[k - 1], demo[k]) in self._labels]
        steps = steps[: steps.index(known[0])] if known else steps
        if answer is None and len(steps) > 1:
            try:
                labels = self._label_steps(request, steps)
            except UNRECOVERABLE:
                raise
            except ReasonerError:
                self._batching = False
                labels = {request.index: self._label_step(request)}
            answer = labels.pop(request.index)
            self._labels.update({_label_key(request, demo[k - 1], demo[k]): label for k, label in labels.items()})
        elif answer is None:
            answer = self._label_step(request)
        if isinstance(answer, NoAction):
            raise NoRobotAction(answer.reason)
        return answer

    def _label_step(self, request: TransitionRequest) -> Operator | NoAction:
        vocabulary = Vocabulary.of(request.predicates, request.objects)
        values = stages.transition_values(
            request, self.prompts[COMMON], self.settings.label_context, self.settings.label_window
        )
        return self._run(
            "label_transition",
            "label_transition",
            TransitionAnswer,
            values,
            request.images,
            lambda text: parse_transition(text, vocabulary, self.settings.max_answer_chars),
        )

    def _label_steps(self, request: TransitionRequest, steps: tuple[int, ...]) -> dict[int, Operator | NoAction]:
        vocabulary = Vocabulary.of(request.predicates, request.objects)
        limit = self.settings.max_answer_chars
        values = stages.transitions_values(
            request, steps, self.prompts[COMMON], self.settings.label_context, self.settings.label_window
        )
        return self._run(
            "label_transition",
            "label_transition",
            TransitionsAnswer,
            values,
            stages.batch_images(request, steps),
            lambda text: _first_readable(steps[0], parse_transitions(text, vocabulary, steps, limit)),
            forms=("user batch", "text answer batch"),
        )

    def translate_observation(self, request: ObservationRequest) -> State:
        mode = self.settings.reference_states
        if request.reference_state is not None and mode == "use":
            return request.reference_state
        vocabulary = Vocabulary.of(request.predicates, request.objects)
        prompt = "translate_target" if stages.is_target(request) else "translate_observation"
        values = stages.observation_values(request, self.prompts[COMMON], show_reference=mode == "show")
        return self._run(
            "translate_observation",
            prompt,
            StateAnswer,
            values,
            request.images,
            lambda text: parse_state(text, vocabulary, self.settings.max_answer_chars),
        )

    def propose_goal(self, request: GoalRequest) -> tuple[Literal, ...] | None:
        vocabulary = Vocabulary.of(request.predicates, request.objects)
        return self._run(
            "propose_goal",
            "propose_goal",
            GoalAnswer,
            stages.goal_values(request),
            (),
            lambda text: parse_goal(text, vocabulary, self.settings.max_answer_chars),
        )

    def propose_patch(self, request: PatchRequest) -> Patch:
        vocabulary = Vocabulary.of(request.predicates, request.objects)
        procedure = stages.patch_procedure(request)
        return self._run(
            "propose_patch",
            "propose_patch",
            PatchAnswer,
            stages.patch_values(request),
            request.images,
            lambda text: parse_patch(text, vocabulary, procedure, self.settings.max_answer_chars),
        )

    def write_code(self, request: CodeRequest) -> str:
        """The program; `OperatorRefused` when the model says a step cannot be carried out."""
        values = stages.code_values(request, self.prompts[COMMON])
        steps = len(request.procedure)
        answer = self._run(
            "write_code",
            "write_code",
            CodeAnswer,
            values,
            request.images,
            lambda text: parse_code(text, self.settings.max_answer_chars, steps),
        )
        if isinstance(answer, CodeRefusal):
            op = request.procedure[answer.step - 1]
            raise OperatorRefused(
                op.name,
                f"the code writer cannot realise step {answer.step} ({op.name}): {answer.reason}",
                tuple(map(str, op.effects)),
            )
        return answer

    def ask(self, question: Question, read: Callable[[str], T]) -> T:
        """A baseline's free-form stage: its prompt file filled with the question's values."""
        limit = self.settings.max_answer_chars

        def unwrap(text: str) -> T:
            if len(text) > limit:
                raise AnswerError(
                    f"the answer is {len(text)} characters long, over the limit of {limit}; answer briefly"
                )
            if looks_like_json(text):
                data = json_object(text)
                if set(data) <= set(TextAnswer.model_fields):
                    text = validate(TextAnswer, data).answer
            return read(text)

        return self._run(question.prompt, question.prompt, TextAnswer, dict(question.values), question.images, unwrap)

    def usage(self) -> Mapping[str, StageUsage]:
        return MappingProxyType(dict(self._usage))

    def records(self) -> tuple[CallRecord, ...]:
        """Every answer obtained so far, in order, with its cost and why it was refused if it was."""
        return tuple(self._records)

    # ------------------------------------------------------------ the stage loop

    def _system(self, prompt: str, model: type[Answer], mode: OutputMode, text_form: str = "text answer") -> str:
        template = self.prompts[prompt]
        if mode is OutputMode.TEXT:
            return template.render("system", {}) + "\n\n" + template.render(text_form, {})
        forms = self.prompts[COMMON]
        # only answers made of literals are told how to write one
        note = forms.render("literal strings", {}) if model in LITERAL_ANSWERS else ""
        form = forms.render("json answer", {"fields": field_guide(model), "literal_note": note}).strip()
        if model is TextAnswer:
            form = template.render(text_form, {}) + "\n\n" + form
        return template.render("system", {}) + "\n\n" + form

    def _run(
        self,
        stage: str,
        prompt: str,
        model: type[Answer],
        values: Mapping[str, str],
        images: Sequence[Image],
        parse: Callable[[str], T],
        forms: tuple[str, str] = ("user", "text answer"),
    ) -> T:
        """Ask until an answer parses; `forms` names the prompt file's user section and text-answer form."""
        user_form, text_form = forms
        user = self.prompts[prompt].render(user_form, values)
        sent_images = tuple(images) if self.settings.images else ()
        schema = strict_schema(model)
        turns: list[Message] = []
        problem = ""
        for attempt in range(self.settings.max_reasks + 1):
            base = (user_message(user, sent_images), *turns)

            def render(mode: OutputMode, base: tuple[Message, ...] = base) -> tuple[Message, ...]:
                return (text_message("system", self._system(prompt, model, mode, text_form)), *base)

            try:
                reply = self.endpoint.ask(stage, render, schema)
            except ReasonerError:
                self._add(stage, StageUsage(failures=1))
                raise
            try:
                value = parse(reply.text)
            except ANSWER_PROBLEMS as exc:
                problem = str(exc)
                if reply.finish_reason == "length":
                    problem += " (the answer was cut off at the output token limit: answer more briefly)"
                self._account(stage, attempt, reply, problem, transcript(render(self.endpoint.mode)))
                turns += [
                    text_message("assistant", _echo(reply.text)),
                    text_message("user", self.prompts[COMMON].render("reask", {"error": problem})),
                ]
                continue
            self._account(stage, attempt, reply, "", transcript(render(self.endpoint.mode)))
            return value
        self._add(stage, StageUsage(failures=1))
        raise AnswerError(
            f"stage {stage}: no usable answer in {self.settings.max_reasks + 1} tries from model "
            f"{self.settings.model!r}; the last problem: {problem}"
        )

    def _account(self, stage: str, attempt: int, reply: ChatReply, problem: str, prompt: str) -> None:
        self._records.append(
            CallRecord(
                stage,
                attempt,
                reply.input_tokens,
                reply.output_tokens,
                reply.seconds,
                reply.cached,
                reply.retries,
                problem,
                prompt,
                reply.text,
            )
        )
        self._add(
            stage,
            StageUsage(
                calls=1,
                input_tokens=reply.input_tokens,
                output_tokens=reply.output_tokens,
                seconds=reply.seconds,
                reasks=1 if attempt > 0 else 0,
                cached=1 if reply.cached else 0,
                retries=reply.retries,
            ),
        )

    def _add(self, stage: str, usage: StageUsage) -> None:
        self._usage[stage] = self._usage.get(stage, StageUsage()) + usage


def _first_readable(
    first: int, read: tuple[dict[int, Operator | NoAction], dict[int, str]]
) -> dict[int, Operator | NoAction]:
    """The labels of a batch whose first step reads; a later step that does not read is asked
    again when its turn comes, on its own or at the head of the next batch."""
    labels, problems = read
    if first in problems:
        listed = "; ".join(f"step {step}: {problem}" for step, problem in sorted(problems.items()))
        raise AnswerError(listed)
    return labels


def _label_key(request: TransitionRequest, before: State, after: State) -> tuple[object, ...]:
    """A step by what it is, not its number: the world model renumbers steps when it joins one to a neighbour."""
    return (request.instruction, request.objects, request.predicates, before, after)


def _echo(text: str) -> str:
    if len(text) <= ECHO_LIMIT:
        return text
    return text[:ECHO_LIMIT] + f"\n[... {len(text) - ECHO_LIMIT} more characters not repeated]"
