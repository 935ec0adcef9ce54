"""MoReVQA (supplementary B.5, figure 15): event parsing, grounding, and reasoning over visual questions.

M1 parses the instruction into events held in a shared memory; M2 grounds them in the
target's views, and a generated verification call, executed by the VLM over the target,
checks that the grounded queue would succeed (a refusal goes back to grounding with its
reason, at most `GROUNDING_TRIES` times); M3 asks three procedural questions per event,
answers them from the target, and plans from the queue, the answers and the target's state.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

from nesycr.errors import AnswerError
from nesycr.methods.adaptation import AdaptationStep
from nesycr.methods.baselines.common import (
    VLMBaseline,
    describe_domain,
    embodiment_text,
    numbered,
    objects_text,
    state_text,
)
from nesycr.methods.baselines.reading import dashed_items, json_fields, numbered_steps, single_fenced_line, text_list
from nesycr.methods.problem import TransferProblem
from nesycr.methods.specification import TaskSpecification

GROUNDING_TRIES = 3
"""Groundings tried before the last one is used unverified."""
CONJUNCTIONS = ("and", "or", "none")


@dataclass(frozen=True)
class ParsedEvents:
    """M1's shared memory: the question, its events and their objects."""

    question: str
    events: tuple[str, ...]
    objects: tuple[str, ...]


def read_events(answer: str) -> ParsedEvents:
    data = json_fields(answer, ("question", "conjunction", "parse_event", "event_object"))
    if str(data["conjunction"]).strip().lower() not in CONJUNCTIONS:
        raise AnswerError(f"conjunction {data['conjunction']!r} is not one of And, Or, None")
    question = str(data["question"]).strip()
    if not question:
        raise AnswerError("the question is empty: rephrase the instruction as a question")
    return ParsedEvents(
        question, text_list(data["parse_event"], "parse_event"), text_list(data["event_object"], "event_object")
    )


def read_grounding(answer: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    data = json_fields(answer, ("parse_event", "event_object"))
    events = text_list(data["parse_event"], "parse_event")
    objects = text_list(data["event_object"], "event_object")
    if len(objects) != len(events):
        raise AnswerError(f"{len(events)} events but {len(objects)} event objects: give one event_object per event")
    return events, objects


def read_verdict(answer: str) -> tuple[bool, str]:
    data = json_fields(answer, ("verified", "reason"))
    verified: Any = data["verified"]
    if isinstance(verified, str) and verified.strip().lower() in {"true", "false"}:
        verified = verified.strip().lower() == "true"
    if not isinstance(verified, bool):
        raise AnswerError(f"field 'verified' must be true or false, not {verified!r}")
    return verified, str(data["reason"]).strip()


def read_vqa_calls(answer: str) -> tuple[str, ...]:
    calls = tuple(line.strip() for line in answer.splitlines() if line.strip().startswith("vqa("))
    if not calls:
        raise AnswerError('the answer has no vqa(...) line: write vqa("How to <event>?") and its sub-questions')
    return calls


def grounded_queue(events: tuple[str, ...], objects: tuple[str, ...]) -> tuple[str, ...]:
    """Each grounded event with the objects it acts on, as the shared memory holds it."""
    return tuple(f"{event} [{what}]" for event, what in zip(events, objects, strict=True))


class MoReVQA(VLMBaseline):
    name = "morevqa"

    def specify(self, problem: TransferProblem) -> TaskSpecification:
        parsed = self.ask("morevqa_events", read_events, instruction=problem.instruction)
        domain = describe_domain(self, problem)
        verify_api = self.ask(
            "morevqa_verify_api",
            lambda text: single_fenced_line(text, "verification call"),
            question=parsed.question,
        )
        trace: list[AdaptationStep] = []
        feedback = ""
        queue: tuple[str, ...] = parsed.events
        for attempt in range(1, GROUNDING_TRIES + 1):
            events, objects = self.ask(
                "morevqa_grounding",
                read_grounding,
                problem.target_images,
                domain=domain,
                objects=objects_text(problem.target_objects),
                embodiment=embodiment_text(problem.embodiment),
                events=json.dumps(list(parsed.events)),
                event_objects=json.dumps(list(parsed.objects)),
                feedback=f"\nThe previous grounding would fail: {feedback}\n" if feedback else "",
            )
            queue = grounded_queue(events, objects)
            verified, reason = self.ask(
                "morevqa_verify",
                read_verdict,
                problem.target_images,
                verify_api=verify_api,
                question=parsed.question,
                event_queue=numbered(queue),
            )
            if verified:
                break
            feedback = reason or "the task would not succeed"
            trace.append(AdaptationStep(attempt, None, None, (), (), None, f"grounding refused: {feedback}"))
        calls = self.ask("morevqa_vqa_api", read_vqa_calls, event_queue=numbered(queue))
        answers = self.ask(
            "morevqa_vqa",
            dashed_items,
            problem.target_images,
            objects=objects_text(problem.target_objects),
            state=state_text(problem.target_state),
            vqa="\n".join(calls),
        )
        steps = self.ask(
            "morevqa_plan",
            numbered_steps,
            problem.target_images,
            predicates=self.predicates.glossary(),
            event_queue=numbered(queue),
            objects=objects_text(problem.target_objects),
            embodiment=embodiment_text(problem.embodiment),
            state=state_text(problem.target_state),
            vqa_answer="\n".join(f"- {a}" for a in answers),
        )
        return self.specification(problem, steps, trace=tuple(trace), used=len(trace))
