"""The stages of one benchmark episode, each a function of what it needs.

demonstrate → set up the target → specify → synthesise → execute → judge. A stage raises a
`NesycrError` when it fails; `nesycr.bench.episode` turns that into the recorded failure of
the stage, in one place. The stages know nothing of each other, so each can be tested alone
with fakes.
"""

from __future__ import annotations

import time
from pathlib import Path

from nesycr.bench.jobs import EpisodeJob, Video
from nesycr.bench.perturbation import parse_perturbation
from nesycr.bench.renaming import alias_map, rename_names, rename_state, renamed_api
from nesycr.bench.timing import Stopwatch
from nesycr.env.api_spec import api_reference
from nesycr.env.config import Side
from nesycr.env.demonstration import (
    Demonstration,
    demonstration_folder,
    is_saved,
    load,
    record_demonstration,
    save,
)
from nesycr.env.scenario import LiveScenario
from nesycr.env.tasks.base import Outcome
from nesycr.methods.problem import Method, TransferProblem
from nesycr.methods.specification import TaskSpecification
from nesycr.methods.synthesis import Program, synthesise
from nesycr.policy import Limits, PolicyOutcome, describe_rules, run_policy
from nesycr.reasoning.protocol import Image, Reasoner
from nesycr.symbolic.atoms import State


def demonstrate(job: EpisodeJob, *, with_images: bool, scratch: Path) -> tuple[Demonstration, bool]:
    """The source demonstration from the job's cache, or recorded now (and cached); True if recorded.

    Without a cache folder, a demonstration that needs its views is recorded into `scratch`,
    which must outlive the episode's use of the images. A cached demonstration without the
    views, or without the film track a filmed job needs, is recorded again (recording is
    deterministic, so only what was missing changes).
    """
    source = job.side(Side.SOURCE)
    film = job.video is not Video.OFF
    if job.demo_dir is None:
        frames_dir = scratch / "demonstration" if with_images else None
        return record_demonstration(source, frames_dir=frames_dir, config_name=job.config_name, film=film), True
    folder = demonstration_folder(job.demo_dir, job.config_name, job.episode_id, Side.SOURCE, job.seed)
    if is_saved(folder):
        demo = load(folder)
        if (demo.views or not with_images) and (demo.film is not None or not film):
            return demo, False
    demo = record_demonstration(
        source, frames_dir=folder if with_images else None, config_name=job.config_name, film=film
    )
    save(demo, folder)
    return demo, True


def images(views: dict[str, bytes], caption: str) -> tuple[Image, ...]:
    return tuple(Image(caption=f"{caption} {view}", png=png) for view, png in views.items())


def transfer_problem(
    job: EpisodeJob,
    demo: Demonstration,
    target_state: State,
    target_objects: tuple[str, ...],
    target_views: dict[str, bytes],
    names: dict[str, str],
) -> TransferProblem:
    """What the method is shown: the demonstration, the target's state and, when given, the views.

    `names` maps every object to the alias the method sees (empty: the real names).
    """
    target = job.side(Side.TARGET)
    states = demo.states
    if job.perturbation is not None:
        states = parse_perturbation(job.perturbation).apply(
            states, demo.objects, seed=job.seed, config=job.config_name, episode_id=job.episode_id
        )
    return TransferProblem(
        instruction=demo.instruction,
        demo_states=tuple(rename_state(s, names) for s in states),
        demo_objects=rename_names(demo.objects, names),
        target_state=rename_state(target_state, names),
        target_objects=rename_names(target_objects, names),
        embodiment=target.embodiment,
        budget=job.cell.exploration_budget,
        demo_images=tuple(images({v: k.png(v) for v in demo.views}, f"keyframe {k.index}") for k in demo.keyframes)
        if target_views
        else (),
        target_images=images(target_views, "target"),
    )


def specify(method: Method, problem: TransferProblem, clock: Stopwatch) -> TaskSpecification:
    """Run the method; the time it spends outside the reasoner is the symbolic tool's."""
    reasoner_before = clock.seconds.get("reasoner", 0.0)
    started = time.perf_counter()
    specification = method.specify(problem)
    in_reasoner = clock.seconds.get("reasoner", 0.0) - reasoner_before
    clock.add("symbolic", max(time.perf_counter() - started - in_reasoner, 0.0))
    return specification


def synthesise_program(
    specification: TaskSpecification, reasoner: Reasoner, views: dict[str, bytes], facts: str
) -> Program:
    """The program for the target's API, with the sandbox's rules beside the API text, the target's
    views (where the reasoner reads images) and the geometry of its lids and drawers."""
    reference = api_reference(specification.embodiment) + "\n\n" + describe_rules()
    return synthesise(specification, reasoner, api_reference=reference, images=images(views, "target"), scene=facts)


def execute(program: Program, live: LiveScenario, names: dict[str, str], limits: Limits | None) -> PolicyOutcome:
    """Run the program in the sandbox against the target's API, under the aliases it was written with."""
    functions = live.api.functions()
    if names:
        functions = renamed_api(functions, names)
    return run_policy(program.source, functions, limits)


def judge(live: LiveScenario) -> tuple[tuple[str, Outcome], ...]:
    """Every subtask's outcome once the target has come to rest."""
    return live.judge()


def object_aliases(job: EpisodeJob, demo: Demonstration, target_objects: tuple[str, ...]) -> dict[str, str]:
    """The aliases the method sees when the job hides object names; empty otherwise."""
    return alias_map((*demo.objects, *target_objects)) if job.rename_objects else {}
