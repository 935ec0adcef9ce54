"""One benchmark episode end to end: demonstrate, specify, synthesise, execute, judge.

Every stage that can fail is caught as the failure of that stage and recorded in the
result; later stages that depend on it are skipped, and the target task is still judged,
so a crash never removes an episode from the metrics.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from nesycr.bench.categories import split_config_name
from nesycr.bench.jobs import EpisodeJob
from nesycr.bench.renaming import alias_map, rename_names, rename_state, renamed_api
from nesycr.bench.results import EpisodeResult, ErrorRecord, SubtaskResult, dump_json
from nesycr.bench.timing import Stopwatch, TimedReasoner
from nesycr.env.api import PrimitiveAPI
from nesycr.env.api_spec import api_reference
from nesycr.env.config import ConfigFile, EpisodeConfig, ScenarioSide, Side
from nesycr.env.demonstration import Demonstration, final_results, load, record_demonstration, save
from nesycr.env.observer import observe
from nesycr.env.render import Renderer, world_centres
from nesycr.env.scene import build_scenario
from nesycr.env.tasks.composite import CompositeTracker
from nesycr.env.world import World
from nesycr.errors import BenchError, NesycrError
from nesycr.methods.budget import exploration_budget
from nesycr.methods.problem import TransferProblem
from nesycr.methods.registry import make_method
from nesycr.methods.specification import TaskSpecification
from nesycr.methods.synthesis import Program, synthesise
from nesycr.policy import Limits, PolicyOutcome, describe_rules, run_policy
from nesycr.reasoning.protocol import Image
from nesycr.reasoning.registry import make_reasoner
from nesycr.symbolic.atoms import State

IMAGE_REASONERS = frozenset({"llm"})
"""Reasoners that look at the views; the offline one reads symbolic states only."""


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
    result: EpisodeResult | None = None


def sides(job: EpisodeJob) -> tuple[EpisodeConfig, ScenarioSide, ScenarioSide]:
    """The job's episode and its source and target scenarios, with the file's embodiment-atom rule."""
    axis, density = split_config_name(job.config_name)
    episode = EpisodeConfig.model_validate(job.episode)
    config = ConfigFile(name=job.config_name, axis=axis, density=density, episodes=(episode,))
    source = config.scenario(episode.episode_id, Side.SOURCE, job.seed)
    target = config.scenario(episode.episode_id, Side.TARGET, job.seed)
    return episode, source, target


def demonstration_for(
    job: EpisodeJob, side: ScenarioSide, *, with_images: bool, scratch: Path
) -> tuple[Demonstration, bool]:
    """The source demonstration from the job's cache, or recorded now (and cached); True if recorded.

    Without a cache folder, a demonstration that needs its views is recorded into `scratch`,
    which must outlive the episode's use of the images.
    """
    if job.demo_dir is None:
        frames_dir = scratch / "demonstration" if with_images else None
        return record_demonstration(side, frames_dir=frames_dir, config_name=job.config_name), True
    folder = Path(job.demo_dir) / job.config_name / f"episode_{job.episode_id}_seed_{job.seed}"
    if (folder / "manifest.json").exists():
        demo = load(folder)
        if demo.views or not with_images:
            return demo, False
    frames = folder if with_images else None
    demo = record_demonstration(side, frames_dir=frames, config_name=job.config_name)
    save(demo, folder)
    return demo, True


def _images(demo_or_world: dict[str, bytes], prefix: str) -> tuple[Image, ...]:
    return tuple(Image(caption=f"{prefix} {view}", png=png) for view, png in demo_or_world.items())


def _render(world: World) -> dict[str, bytes]:
    with Renderer(world.model) as renderer:
        return renderer.pngs(world.data, world_centres(world))


def execute_episode(job: EpisodeJob, *, limits: Limits | None = None, render: bool = False) -> EpisodeRun:
    """Run one episode; never raises for a failure inside the episode (it is in `run.errors`)."""
    with tempfile.TemporaryDirectory(prefix="nesycr-episode-") as scratch:
        return _execute_episode(job, limits, render, Path(scratch))


def _execute_episode(job: EpisodeJob, limits: Limits | None, render: bool, scratch: Path) -> EpisodeRun:
    started = time.perf_counter()
    clock = Stopwatch()
    run = EpisodeRun(job)
    episode, source, target = sides(job)
    axis, density = split_config_name(job.config_name)
    with_images = job.reasoner in IMAGE_REASONERS
    reasoner = None
    names: dict[str, str] = {}

    def fail(stage: str, exc: BaseException) -> None:
        run.errors.append(ErrorRecord(stage=stage, kind=type(exc).__name__, message=str(exc)))

    try:
        with clock.measure("simulation"):
            run.demonstration, _ = demonstration_for(job, source, with_images=with_images, scratch=scratch)
        if not run.demonstration.result.success:
            run.errors.append(
                ErrorRecord(
                    stage="demonstration",
                    kind="ExpertFailed",
                    message=f"the expert did not fully succeed in the source: {run.demonstration.result}",
                )
            )
    except NesycrError as exc:
        fail("demonstration", exc)

    with clock.measure("simulation"):
        scene = build_scenario(target)
        world = World(scene)
        tracker = CompositeTracker(scene.tasks)
        world.add_check_hook(tracker.update)
        api = PrimitiveAPI(world)
        run.target_state = observe(world, embodiment_atom=target.embodiment_atom)
        run.target_objects = world.object_names
    before: dict[str, bytes] = {}
    if render or with_images:
        with clock.measure("rendering"):
            before = _render(world)
            run.images.update({f"before_{k}": v for k, v in before.items()})

    if run.demonstration is not None:
        try:
            reasoner = TimedReasoner(make_reasoner(job.reasoner, **job.reasoner_options), clock)
            method = make_method(job.method, reasoner=reasoner)
            demo = run.demonstration
            names = alias_map((*demo.objects, *run.target_objects)) if job.rename_objects else {}
            problem = TransferProblem(
                instruction=demo.instruction,
                demo_states=tuple(rename_state(s, names) for s in demo.states),
                demo_objects=rename_names(demo.objects, names),
                target_state=rename_state(run.target_state, names),
                target_objects=rename_names(run.target_objects, names),
                embodiment=target.embodiment,
                budget=exploration_budget(axis, density),
                demo_images=tuple(
                    _images({v: k.png(v) for v in demo.views}, f"keyframe {k.index}") for k in demo.keyframes
                )
                if with_images
                else (),
                target_images=_images(before, "target") if with_images else (),
            )
            reasoner_before = clock.seconds.get("reasoner", 0.0)
            method_started = time.perf_counter()
            run.specification = method.specify(problem)
            in_reasoner = clock.seconds.get("reasoner", 0.0) - reasoner_before
            clock.add("symbolic", max(time.perf_counter() - method_started - in_reasoner, 0.0))
            run.program = synthesise(
                run.specification,
                reasoner,
                target.embodiment,
                api_reference=api_reference(target.embodiment) + "\n\n" + describe_rules(),
            )
        except NesycrError as exc:
            fail("specify" if run.specification is None else "synthesis", exc)

    if run.program is not None:
        with clock.measure("simulation"):
            functions = api.functions(target.embodiment)
            if job.rename_objects:
                functions = renamed_api(functions, names)
            run.outcome = run_policy(run.program.source, functions, limits)
        if not run.outcome.ok:
            run.errors.append(
                ErrorRecord(stage="policy", kind=str(run.outcome.status), message=run.outcome.message)
            )
    with clock.measure("simulation"):
        resolved = final_results(world, tracker)
    if render:
        with clock.measure("rendering"):
            run.images.update({f"after_{k}": v for k, v in _render(world).items()})

    seconds = {"reasoner": 0.0, "symbolic": 0.0, "simulation": 0.0, **clock.seconds}
    seconds["total"] = time.perf_counter() - started
    usage = reasoner.usage() if reasoner is not None else {}
    spec = run.specification
    run.result = EpisodeResult(
        config=job.config_name,
        episode_id=episode.episode_id,
        seed=job.seed,
        method=job.method,
        reasoner=job.reasoner,
        axis=axis,
        density=density,
        subtasks=tuple(SubtaskResult(task=task, outcome=outcome.value) for task, outcome in resolved),
        n_subtasks=len(scene.tasks),
        goal_label=tracker.goal_label,
        goal_sequence=tracker.goal_sequence,
        demo_goal_sequence=run.demonstration.result.goal_sequence if run.demonstration else (),
        errors=tuple(run.errors),
        timings=seconds,
        reasoner_usage=dict(usage),
        adaptation={
            "converged": spec.converged,
            "budget": spec.budget,
            "used": spec.budget_used,
            "operators": len(spec.procedure),
        }
        if spec is not None
        else {},
        policy_status=str(run.outcome.status) if run.outcome is not None else "",
    )
    if job.artifacts_dir is not None:
        write_artifacts(run, Path(job.artifacts_dir))
    return run


def write_artifacts(run: EpisodeRun, folder: Path) -> dict[str, Path]:
    """specification.json, program.py, result.json, outcome.json and the before/after views."""
    if run.result is None:
        raise BenchError("write_artifacts needs a finished episode")
    folder.mkdir(parents=True, exist_ok=True)
    files: dict[str, Path] = {}
    if run.specification is not None:
        files["specification"] = folder / "specification.json"
        files["specification"].write_text(run.specification.to_json() + "\n")
    if run.program is not None:
        files["program"] = folder / "program.py"
        files["program"].write_text(run.program.source.rstrip() + "\n")
    if run.outcome is not None:
        files["outcome"] = folder / "outcome.json"
        dump_json(files["outcome"], run.outcome.to_dict())
    files["result"] = folder / "result.json"
    dump_json(files["result"], run.result.model_dump(mode="json"))
    for name, png in run.images.items():
        files[name] = folder / f"{name}.png"
        files[name].write_bytes(png)
    return files


def run_episode(job: EpisodeJob) -> EpisodeResult:
    """The bench's episode function: one JSON line's worth of result."""
    result = execute_episode(job).result
    if result is None:
        raise BenchError(f"episode {job.key} produced no result")
    return result
