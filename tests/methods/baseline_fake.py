"""A fake VLM for the six baselines, behind the same local HTTP server as NeSyCR's (tests/reasoning).

It recognises each baseline stage by its system prompt and answers in the form the prompt
asks for. What it plans comes from an oracle: the procedure NeSyCR's offline pipeline
adapted for the same problem, which the test hands it. So the baselines' own flow is what
is tested (the prompts, the answers parsed, the loops, the code written from the plan and
run in the simulator), with a model that knows a plan that works, as a competent one would.
The fake writes code the way tests/reasoning's fake does: the offline code writer, given
the oracle's operators for the steps the prompt names.
"""

from __future__ import annotations

import importlib.util
import json
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import pytest
from pytest_httpserver import HTTPServer
from werkzeug import Request, Response

from nesycr.embodiment import Embodiment
from nesycr.errors import ReasonerError
from nesycr.reasoning.llm.standin import section as labelled_block
from nesycr.reasoning.offline import OfflineReasoner
from nesycr.reasoning.protocol import CodeRequest
from nesycr.symbolic.atoms import Literal, State
from nesycr.symbolic.execution import apply_effects
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.text import parse_state
from tests.reasoning.llm_fake_server import PATH, competent_answer, completion, stage_of, text_of

OPENINGS = (
    ("You describe robot scenes.", "demo2code_observation"),
    ("You infer robot actions", "demo2code_actions"),
    ("You describe robot tasks.", "describe_domain"),
    ("You plan robot tasks a few steps at a time", "statler_plan"),
    ("You plan robot tasks. You are given the events", "morevqa_plan"),
    ("You plan robot tasks. You are given a description", "gpt4v_plan"),
    ("You turn robot demonstrations into action plans.", "critic_initial_plan"),
    ("You criticise robot action plans.", "critic_feedback"),
    ("You correct robot action plans.", "critic_correction"),
    ("You parse robot task instructions", "morevqa_events"),
    ("You ground task events", "morevqa_grounding"),
    ("You write verification calls", "morevqa_verify_api"),
    ("You check whether a task can succeed", "morevqa_verify"),
    ("You write visual questions", "morevqa_vqa_api"),
    ("You answer questions about a robot's scene.", "morevqa_vqa"),
    ("You recommend PDDL actions", "llm_dm_actions"),
    ("You propose predicates for PDDL", "llm_dm_predicates"),
    ("You write PDDL actions", "llm_dm_action"),
    ("You write PDDL problems", "llm_dm_problem"),
    ("You repair PDDL domains.", "llm_dm_refine"),
    ("You translate PDDL plans", "llm_dm_translate"),
)
GARBLED = "I am not sure what to answer here."
VLM_METHODS = ("demo2code", "gpt4v_robotics", "critic_v", "morevqa", "statler", "llm_dm")
HAS_PLANNER = importlib.util.find_spec("up_fast_downward") is not None


def vlm_methods() -> list[Any]:
    """The six methods as test parameters, LLM-DM skipped where Fast Downward is not installed."""
    return [
        pytest.param(m, marks=pytest.mark.skipif(m == "llm_dm" and not HAS_PLANNER, reason="no Fast Downward"))
        for m in VLM_METHODS
    ]


def baseline_stage(body: dict[str, Any]) -> str:
    system = text_of(body["messages"][0])
    for opening, stage in OPENINGS:
        if system.startswith(opening):
            return stage
    return stage_of(body)


def _block(text: str, label: str) -> str:
    """The lines after `label` up to the first blank line."""
    rest = text.split(label + "\n", 1)[1]
    return rest.split("\n\n", 1)[0].strip()


def _line(text: str, label: str) -> str:
    match = re.search(rf"^{re.escape(label)} (.*)$", text, re.MULTILINE)
    assert match, f"no {label!r} line in the prompt"
    return match.group(1).strip()


def _numbered(names: Sequence[str]) -> str:
    return "\n".join(f"{i}. {name}" for i, name in enumerate(names, start=1))


def _state(text: str) -> State:
    return frozenset() if text == "None" else parse_state(text)


def _plain(op: Operator) -> list[Literal]:
    """The operator's literals, without its foralls (the action prompt allows none)."""
    return [c for c in (*op.preconditions, *op.effects) if isinstance(c, Literal)]


def _objects_of(op: Operator) -> list[str]:
    return sorted({a for lit in _plain(op) for a in lit.atom.args})


def kind_predicate(name: str) -> str:
    """The unary predicate the fake proposes to say which object a parameter is: red_cube -> IsRedCube."""
    return "Is" + "".join(part.capitalize() for part in re.split(r"[^A-Za-z0-9]+", name) if part)


def _lifted(op: Operator) -> str:
    """The operator as a PDDL action over one parameter per object it names, each tied to its object by kind."""
    variables = {o: f"?o{i}" for i, o in enumerate(_objects_of(op), start=1)}

    def literal(lit: Literal) -> str:
        atom = "(" + " ".join((lit.atom.predicate, *(variables[a] for a in lit.atom.args))) + ")"
        return atom if lit.positive else f"(not {atom})"

    kinds = [f"({kind_predicate(o)} {v})" for o, v in variables.items()]
    pre = " ".join([*kinds, *(literal(c) for c in op.preconditions if isinstance(c, Literal))])
    eff = " ".join(literal(lit) for lit in op.effects)
    params = "\n".join(f"{i}. {v}" for i, v in enumerate(variables.values(), start=1)) or "None"
    return (
        f"Name:\n- {op.name}\n\nParameters:\n{params}\n\nPreconditions:\n```\n(and {pre})\n```\n\n"
        f"Effects:\n```\n(and {eff})\n```\n"
    )


@dataclass
class BaselineVLM:
    """Competent answers for every baseline stage; `garble` stages answer badly first, `broken` ones always."""

    oracle: tuple[Operator, ...]
    demonstrated: tuple[Operator, ...]
    goal: tuple[Literal, ...]
    garble: set[str] = field(default_factory=set)
    broken: set[str] = field(default_factory=set)
    bodies: list[dict[str, Any]] = field(default_factory=list)
    verified: bool = False

    def install(self, server: HTTPServer) -> BaselineVLM:
        server.expect_request(PATH, method="POST").respond_with_handler(self.handle)
        return self

    def stages(self) -> list[str]:
        return [baseline_stage(b) for b in self.bodies]

    def user_texts(self, stage: str) -> list[str]:
        return [text_of(b["messages"][1]) for b in self.bodies if baseline_stage(b) == stage]

    def images(self, stage: str) -> list[int]:
        """How many images each request of `stage` carried."""
        counts = []
        for body in self.bodies:
            if baseline_stage(body) != stage:
                continue
            content = body["messages"][1]["content"]
            counts.append(0 if isinstance(content, str) else sum(p["type"] == "image_url" for p in content))
        return counts

    def handle(self, request: Request) -> Response:
        body = json.loads(request.data)
        self.bodies.append(body)
        stage = baseline_stage(body)
        if stage in self.broken or (stage in self.garble and len(body["messages"]) == 2):
            return completion(GARBLED, body["model"])
        answer = self.answer(stage, text_of(body["messages"][1]), body)
        if body.get("response_format", {}).get("type") in {"json_schema", "json_object"}:
            answer = json.dumps({"rationale": "", "answer": answer})
        return completion(answer, body["model"])

    def _names(self) -> list[str]:
        return [op.name for op in self.oracle]

    def _by_name(self, name: str) -> Operator:
        for op in (*self.oracle, *self.demonstrated):
            if op.name == name:
                return op
        raise AssertionError(f"the fake model never planned {name!r}")

    def answer(self, stage: str, user: str, body: dict[str, Any]) -> str:
        plan = _numbered(self._names())
        if stage == "demo2code_observation":
            return f"- The scene at timestep {_line(user, 'Timestep').split()[0]}."
        if stage == "describe_domain":
            return "```" + _line(user, "Instruction:") + "```"
        if stage in {"demo2code_actions", "gpt4v_plan", "morevqa_plan"}:
            return plan
        if stage == "critic_initial_plan":
            return _numbered([op.name for op in self.demonstrated])
        if stage == "critic_feedback":
            current = [line.split(". ", 1)[1] for line in _block(user, "Action plan:").splitlines()]
            return "- No issues" if current == self._names() else "- The plan does not fit this scene; adapt it."
        if stage == "critic_correction":
            current = [line.split(". ", 1)[1] for line in _block(user, "Action plan:").splitlines()]
            return (
                "- The scene needs other actions.\n\n<<<<<<< SEARCH\n"
                + "\n".join(current)
                + ("\n=======\n" + "\n".join(self._names()) + "\n>>>>>>> REPLACE\n")
            )
        if stage == "morevqa_events":
            instruction = _line(user, "Instruction:")
            return json.dumps(
                {
                    "question": f"How can the robot {instruction.rstrip('.').lower()}?",
                    "conjunction": "None",
                    "parse_event": [instruction],
                    "event_object": ["the task's objects"],
                    "classify": "how",
                }
            )
        if stage == "morevqa_grounding":
            return json.dumps({"parse_event": self._names(), "event_object": ["robot"] * len(self.oracle)})
        if stage == "morevqa_verify_api":
            return '```verify_action("the task is done")```'
        if stage == "morevqa_verify":
            first, self.verified = not self.verified, True
            reason = "the first grounding is checked twice" if first else "None"
            return json.dumps({"event_queue": [], "verified": not first, "reason": reason})
        if stage == "morevqa_vqa_api":
            events = _block(user, "Event queue:").splitlines()
            subs = 'vqa(["what is in the way?", "what to hold?", "where to?"])'
            return "\n".join(f'vqa("How to {e}?")\n{subs}' for e in events)
        if stage == "morevqa_vqa":
            return "\n".join("- As the scene shows." for _ in _block(user, "Questions:").splitlines())
        if stage == "statler_plan":
            done = _block(user, "Actions planned so far:")
            count = 0 if done == "None" else len(done.splitlines())
            if count >= len(self.oracle):
                return "Goal reached"
            state = _state(_block(user, "Current state:"))
            step = self.oracle[count : count + 4]
            for op in step:
                state = apply_effects(state, op)
            atoms = "\n".join(f"- {a}" for a in sorted(state))
            return "Action Plan:\n" + _numbered([op.name for op in step]) + f"\n\nPredicted State:\n{atoms}\n"
        if stage == "llm_dm_actions":
            seen = dict.fromkeys(self._names())
            return _numbered([f"{name}: does {name}" for name in seen])
        if stage == "llm_dm_predicates":
            objects = sorted({o for op in self.oracle for o in _objects_of(op)})
            return "\n".join(f"- ({kind_predicate(o)} ?x): ?x is the object called {o}." for o in objects)
        if stage == "llm_dm_action":
            return _lifted(self._by_name(_line(user, "Action:").split(":")[0]))
        if stage == "llm_dm_problem":
            names = [o.strip() for o in _line(user, "Objects in the scene:").split(",")]
            objects = " ".join(names)
            kinds = [f"({kind_predicate(o)} {o})" for o in names if kind_predicate(o) in user]
            init = " ".join([*(str(a) for a in sorted(_state(_block(user, "State of the scene:")))), *kinds])
            goal = " ".join(str(g) for g in self.goal)
            return (
                f"Objects:\n```\n(:objects {objects})\n```\n\nInitial state:\n```\n(:init {init})\n```\n\n"
                f"Goal state:\n```\n(:goal (and {goal}))\n```\n"
            )
        if stage == "llm_dm_translate":
            steps = _block(user, "Plan:").splitlines()
            return _numbered([s.strip("()").split()[0] for s in steps])
        if stage == "write_code" and "Each action with its preconditions and effects:" not in user:
            steps = _block(user, "Procedure:").splitlines()
            procedure = tuple(self._by_name(line.split(": ", 1)[1]) for line in steps)
            request = CodeRequest(
                instruction=_line(user, "Instruction:"),
                objects=tuple(o.strip() for o in _line(user, "Objects in the scene:").split(",")),
                embodiment=self.oracle_embodiment(user),
                procedure=procedure,
                api_reference=labelled_block(user, "Available functions:"),
            )
            return f"```python\n{OfflineReasoner().write_code(request)}\n```\n"
        try:
            return competent_answer(body)
        except ReasonerError as exc:  # a model writes a program even for a plan it cannot carry out
            return f"```python\n# cannot carry this plan out: {exc}\npass\n```\n"

    @staticmethod
    def oracle_embodiment(user: str) -> Embodiment:
        return Embodiment.SUCTION if "VacuumSuction" in _line(user, "The robot's end effector:") else Embodiment.GRIPPER
