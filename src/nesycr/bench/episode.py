"""One benchmark episode end to end: demonstrate, specify, synthesise, execute, judge.

The stages are functions (`nesycr.bench.stages`); here they run in order, and `attempt` is
the one place where a stage's failure becomes a recorded failure of that stage. Later
stages that depend on a failed one are skipped, and the target task is still judged, so a
crash never removes an episode from the metrics.
"""

from __future__ import annotations

import dataclasses
import json
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import Any, TypeVar

from nesycr.bench import stages
from nesycr.bench.jobs import EpisodeJob, Video
from nesycr.bench.page import episode_page
from nesycr.bench.results import EpisodeResult, ErrorRecord, SubtaskResult, dump_json
from nesycr.bench.timing import Stopwatch, TimedReasoner
from nesycr.env.config import Side
from nesycr.env.demonstration import Demonstration
from nesycr.env.film import FILM_FPS, FilmTrack
from nesycr.env.scenario import LiveScenario, open_scenario, write_film
from nesycr.env.scene_facts import scene_facts
from nesycr.errors import BenchError, NesycrError, OperatorRefused, writable
from nesycr.methods.registry import make_method
from nesycr.methods.specification import TaskSpecification
from nesycr.methods.synthesis import Program
from nesycr.methods.world_model import Refusal
from nesycr.policy import Limits, PolicyOutcome
from nesycr.reasoning.protocol import Reasoner
from nesycr.reasoning.registry import make_reasoner
from nesycr.symbolic.atoms import State

T = TypeVar("T")

REFUSAL_ROUNDS = 3
"""How many refused operators one episode sends back to the world model before synthesis fails."""


@dataclass
class EpisodeRun:
    """What an episode produced, for `nesycr run` to show and write; `result` is its JSON line."""

    job: EpisodeJob
    demonstration: Demonstration | None = None
    target_state: State | None = None
    target_objects: tuple[str, ...] = ()
    specification: TaskSpecification | None = None
    program: Program | None = None
    outcome: PolicyOutcome | None = None
    errors: list[ErrorRecord] = field(default_factory=list)
    images: dict[str, bytes] = field(default_factory=dict)
    films: dict[str, Path] = field(default_factory=dict)
    """The videos and keyframe stills written for the episode's page, by file stem."""
    calls: tuple[Any, ...] = ()
    """The reasoner's calls with prompts and answers (`CallRecord`s of the VLM reasoner; none offline)."""
    result: EpisodeResult | None = None

    def attempt(self, stage: str, step: Callable[[], T]) -> T | None:
        """Run one stage; its failure is recorded as that stage's, and None stands for its value."""
        try:
            return step()
        except NesycrError as exc:
            self.fail(stage, exc)
            return None

    def fail(self, stage: str, exc: NesycrError) -> None:
        """Record `exc` as the failure of `stage`."""
        self.errors.append(ErrorRecord(stage=stage, kind=type(exc).__name__, message=str(exc)))

    def note(self, stage: str, kind: str, message: str) -> None:
        """A stage that produced its value but fell short (the expert's failure, a program that failed)."""
        self.errors.append(ErrorRecord(stage=stage, kind=kind, message=message))


def specify_and_synthesise(
    run: EpisodeRun,
    specify: Callable[[tuple[Refusal, ...]], TaskSpecification],
    reasoner: Reasoner,
    views: dict[str, bytes],
    facts: str,
) -> tuple[TaskSpecification | None, Program | None]:
    """Specify, then synthesise; an operator the code writer refuses goes back to the world model.

    Each refusal is added to what the method is told, and the method is asked again, up to
    `REFUSAL_ROUNDS` times; the refusal of an operator already sent back is the stage's failure.
    """
    refusals: tuple[Refusal, ...] = ()
    while True:
        specification = run.attempt("specify", partial(specify, refusals))
        if specification is None:
            return None, None
        try:
            return specification, stages.synthesise_program(specification, reasoner, views, facts)
        except OperatorRefused as exc:
            refusal = Refusal(exc.operator, exc.reason, exc.effects)
            if refusal in refusals or len(refusals) >= REFUSAL_ROUNDS:
                run.fail("synthesis", exc)
                return specification, None
            refusals = (*refusals, refusal)
        except NesycrError as exc:
            run.fail("synthesis", exc)
            return specification, None


def execute_episode(job: EpisodeJob, *, limits: Limits | None = None, render: bool = False) -> EpisodeRun:
    """Run one episode; never raises for a failure inside the episode (it is in `run.errors`)."""
    with tempfile.TemporaryDirectory(prefix="nesycr-episode-") as scratch:
        return _execute_episode(job, limits, render, Path(scratch))


def _execute_episode(job: EpisodeJob, limits: Limits | None, render: bool, scratch: Path) -> EpisodeRun:
    started = time.perf_counter()
    clock = Stopwatch()
    run = EpisodeRun(job)
    reasoner = run.attempt("specify", lambda: TimedReasoner(make_reasoner(job.reasoner, **job.reasoner_options), clock))
    with_images = reasoner is not None and reasoner.reads_images

    if reasoner is not None:
        with clock.measure("simulation"):
            recorded = run.attempt(
                "demonstration", lambda: stages.demonstrate(job, with_images=with_images, scratch=scratch)
            )
        if recorded is not None:
            run.demonstration = recorded[0]
            if not run.demonstration.result.success:
                message = f"the expert did not fully succeed in the source: {run.demonstration.result}"
                run.note("demonstration", "ExpertFailed", message)

    with clock.measure("simulation"):
        live = open_scenario(job.side(Side.TARGET))
        run.target_state = live.observe()
        run.target_objects = live.world.object_names
    before: dict[str, bytes] = {}
    if render or with_images:
        with clock.measure("rendering"):
            before = live.render()
            run.images.update({f"before_{k}": v for k, v in before.items()})
    take = live.world.film(FILM_FPS) if job.video is not Video.OFF else None
    if take is not None:
        take.mark()  # the target before the program: the execution's first still

    names: dict[str, str] = {}
    demo = run.demonstration
    if reasoner is not None and demo is not None:
        names = stages.object_aliases(job, demo, run.target_objects)
        target_state = run.target_state

        views = before if with_images else {}

        def specify(refusals: tuple[Refusal, ...]) -> TaskSpecification:
            method = make_method(job.method, reasoner=reasoner)
            problem = stages.transfer_problem(job, demo, target_state, run.target_objects, views, names)
            return stages.specify(method, replace(problem, refusals=refusals), clock)

        facts = scene_facts(live.world, lambda n: names.get(n, n))
        run.specification, run.program = specify_and_synthesise(run, specify, reasoner, views, facts)

    if run.program is not None:
        with clock.measure("simulation"):
            run.outcome = stages.execute(run.program, live, names, limits)
        if not run.outcome.ok:
            run.note("policy", str(run.outcome.status), run.outcome.message)
    with clock.measure("simulation"):
        resolved = stages.judge(live)
    if take is not None:
        take.mark()  # and at rest after it, as the checks judged it
    if render:
        with clock.measure("rendering"):
            run.images.update({f"after_{k}": v for k, v in live.render().items()})

    run.calls = reasoner.records() if reasoner is not None else ()
    seconds = {"reasoner": 0.0, "symbolic": 0.0, "simulation": 0.0, **clock.seconds}
    seconds["total"] = time.perf_counter() - started
    spec = run.specification
    run.result = job.result(
        subtasks=tuple(SubtaskResult(task=task, outcome=outcome.value) for task, outcome in resolved),
        goal_label=live.tracker.goal_label,
        goal_sequence=live.tracker.goal_sequence,
        demo_goal_sequence=demo.result.goal_sequence if demo is not None else (),
        errors=tuple(run.errors),
        timings=seconds,
        reasoner_usage=dict(reasoner.usage()) if reasoner is not None else {},
        adaptation={
            "converged": spec.converged,
            "budget": spec.budget,
            "used": spec.budget_used,
            "operators": len(spec.procedure),
            **({"planner_seconds": spec.planner_seconds} if spec.planner_seconds else {}),
        }
        if spec is not None
        else {},
        policy_status=str(run.outcome.status) if run.outcome is not None else "",
    )
    if job.artifacts_dir is not None and not (job.failures_only and run.result.success):
        folder = Path(job.artifacts_dir)
        if take is not None and (job.video is Video.ON or not run.result.success):
            filmed = time.perf_counter()
            run.films = _films(job, run, take.track(), live, folder)
            seconds["video"] = time.perf_counter() - filmed
            seconds["total"] = time.perf_counter() - started
            run.result = run.result.model_copy(update={"timings": seconds})
        write_artifacts(run, folder)
    return run


def _films(job: EpisodeJob, run: EpisodeRun, execution: FilmTrack, live: LiveScenario, folder: Path) -> dict[str, Path]:
    """The demonstration's and the execution's videos and stills, rendered now that the run is over."""
    films: dict[str, Path] = {}
    demo = run.demonstration
    if demo is not None and demo.film is not None:
        films.update(write_film(job.side(Side.SOURCE), demo.film, folder, "demonstration"))
    films.update(write_film(job.side(Side.TARGET), execution, folder, "execution", world=live.world))
    return films


def write_artifacts(run: EpisodeRun, folder: Path) -> dict[str, Path]:
    """specification.json, program.py, result.json, outcome.json, the views, the films and index.html."""
    if run.result is None:
        raise BenchError("write_artifacts needs a finished episode")
    folder.mkdir(parents=True, exist_ok=True)
    files: dict[str, Path] = {}
    if run.specification is not None:
        files["specification"] = folder / "specification.json"
        files["specification"].write_text(run.specification.to_json() + "\n")
    if run.program is not None:
        files["program"] = folder / "program.py"
        files["program"].write_text(writable(run.program.source.rstrip()) + "\n", encoding="utf-8")
    if run.outcome is not None:
        files["outcome"] = folder / "outcome.json"
        dump_json(files["outcome"], run.outcome.to_dict())
    files["result"] = folder / "result.json"
    dump_json(files["result"], run.result.model_dump(mode="json"))
    for name, png in run.images.items():
        files[name] = folder / f"{name}.png"
        files[name].write_bytes(png)
    files.update(run.films)
    if run.calls:
        files["calls"] = folder / "calls.jsonl"
        lines = (json.dumps(dataclasses.asdict(call), ensure_ascii=False) for call in run.calls)
        files["calls"].write_text(writable("\n".join(lines)) + "\n", encoding="utf-8")
    files["page"] = folder / "index.html"
    files["page"].write_text(episode_page(run, files), encoding="utf-8")
    return files


def run_episode(job: EpisodeJob) -> EpisodeResult:
    """The bench's episode function: one JSON line's worth of result."""
    result = execute_episode(job).result
    if result is None:
        raise BenchError(f"episode {job.key} produced no result")
    return result
