"""Recording a demonstration: the scripted expert runs in a side while a keyframe follows every call.

A keyframe is read at rest: after a call the world runs on, the arm holding still, until
nothing moves faster than the success checks' `REST_SPEED` (at most `REST_WAIT` seconds).
Read at once, a fruit just let go is still falling or rolling and a released lid still
swinging, so what they do next lands in the following action's change and becomes one of
its effects. The success checks run every 30 steps during the whole run, as the
benchmark's do, and after the last call the scene comes to rest under them
(`LiveScenario.judge`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from nesycr.env.api import ActionCall
from nesycr.env.config import ScenarioSide
from nesycr.env.demonstration.storage import frame_path
from nesycr.env.demonstration.types import RESET_ACTION, Demonstration, ExpertResult, Keyframe, ObjectState
from nesycr.env.expert import run_expert
from nesycr.env.film import FILM_FPS, Take
from nesycr.env.interfaces import RobotWorld
from nesycr.env.observer import observe
from nesycr.env.rules import REST_SPEED
from nesycr.env.scenario import open_scenario
from nesycr.env.stage import VIEWS, tagged_names
from nesycr.env.tasks.base import Outcome
from nesycr.errors import NesycrError

REST_WAIT = 2.0
"""Seconds a keyframe waits at most for the scene to come to rest; past them it is read as it is."""
REST_CHECK_STEPS = 5
"""Simulation steps between two looks at the scene's speeds while waiting."""
STILL_LOOKS = 3
"""Looks in a row that must find the scene at rest."""


def moving_parts(world: RobotWorld) -> tuple[str, ...]:
    """What can move under the robot's hand: free objects and jointed parts (lids, drawers, handles)."""
    return tuple(
        name for name in world.object_names
        if world.scene_object(name).kind.movable or world.scene_object(name).joint is not None
    )


def come_to_rest(world: RobotWorld, parts: tuple[str, ...]) -> int:
    """Step until no part but the one held has moved faster than `REST_SPEED` at `STILL_LOOKS`
    looks in a row (a bouncing fruit is slow at the top of each bounce); return the steps taken."""
    limit = round(REST_WAIT / world.timestep)
    taken = still = 0
    while taken < limit:
        moving = any(world.linear_speed(n) > REST_SPEED for n in parts if n != world.held)
        still = 0 if moving else still + 1
        if still == STILL_LOOKS:
            break
        world.step(REST_CHECK_STEPS)
        taken += REST_CHECK_STEPS
    return taken


class KeyframeRecorder:
    """Turns the world's current state into the next keyframe, rendering it when asked to."""

    def __init__(
        self, world: RobotWorld, *, embodiment_atom: bool, frames_dir: Path | None, take: Take | None = None
    ) -> None:
        self.world = world
        self.embodiment_atom = embodiment_atom
        self.frames_dir = frames_dir
        self.renderer = world.views() if frames_dir is not None else None
        self.take = take
        self.parts = moving_parts(world)
        self.keyframes: list[Keyframe] = []

    def __call__(self, call: ActionCall) -> None:
        """The API's keyframe hook: one keyframe after each successful action call, read at rest."""
        come_to_rest(self.world, self.parts)
        self.snapshot(call.text)

    def snapshot(self, action: str) -> None:
        world = self.world
        index = len(self.keyframes)
        objects = {name: self._object_state(name) for name in world.object_names}
        images: dict[str, Path] = {}
        if self.take is not None:
            self.take.mark()
        if self.renderer is not None and self.frames_dir is not None:
            for key, png in self.renderer.pngs(tagged_names(world)).items():
                path = self.frames_dir / frame_path(key, index)
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_bytes(png)
                images[key] = path
        self.keyframes.append(
            Keyframe(
                index=index,
                action=action,
                sim_step=world.step_count,
                objects=objects,
                state=observe(
                    world,
                    embodiment_atom=self.embodiment_atom,
                    previous=self.keyframes[-1].state if self.keyframes else None,
                ),
                images=images,
            )
        )

    def _object_state(self, name: str) -> ObjectState:
        box = self.world.aabb(name)
        low = (float(box[0, 0]), float(box[0, 1]), float(box[0, 2]))
        high = (float(box[1, 0]), float(box[1, 1]), float(box[1, 2]))
        centre = tuple(float(c) for c in box.mean(axis=0))
        joint = self.world.joint_position(name) if self.world.scene_object(name).joint is not None else None
        return ObjectState(pos=(centre[0], centre[1], centre[2]), bbox=(low, high), joint=joint)

    def close(self) -> None:
        if self.renderer is not None:
            self.renderer.close()


def record_demonstration(
    side: ScenarioSide,
    *,
    frames_dir: Path | None = None,
    config_name: str | None = None,
    rng: np.random.Generator | None = None,
    expert: Callable[..., None] = run_expert,
    film: bool = False,
) -> Demonstration:
    """Run the expert in `side` and return its demonstration (images under `frames_dir` if given).

    `rng` draws the expert's random choices; by default it is the scene's generator (seeded
    from the episode and the side's seed), so a recording is reproducible. Pass as
    `frames_dir` the folder you will `save` the demonstration into, and the frames are
    already where they belong. An expert error (any NesycrError) ends the run and is kept
    in `result.error`; the demonstration is then marked failed, never dropped. With `film`,
    the states at the film rate are kept too (`Demonstration.film`), to be rendered later.
    """
    started = time.perf_counter()
    live = open_scenario(side)
    world, tracker = live.world, live.tracker
    take = world.film(FILM_FPS) if film else None
    recorder = KeyframeRecorder(world, embodiment_atom=side.embodiment_atom, frames_dir=frames_dir, take=take)
    try:
        recorder.snapshot(RESET_ACTION)
        live.api.keyframe_hook = recorder
        generator = rng if rng is not None else live.scene.rng()
        error: str | None = None
        try:
            expert(live.api, live.scene.tasks, generator)
        except NesycrError as failure:
            error = f"{type(failure).__name__}: {failure}"
        resolved = live.judge()
    finally:
        recorder.close()
    success = error is None and all(outcome is Outcome.FULL_SUCCESS for _, outcome in resolved)
    result = ExpertResult(
        success=success,
        subtask_results=tuple((task, outcome.value) for task, outcome in resolved),
        goal_label=tracker.goal_label,
        goal_sequence=tracker.goal_sequence,
        error=error,
        sim_steps=world.step_count,
        sim_seconds=world.time,
        wall_seconds=time.perf_counter() - started,
    )
    return Demonstration(
        instruction=live.scene.instruction,
        objects=world.object_names,
        keyframes=tuple(recorder.keyframes),
        result=result,
        config=side,
        config_name=config_name,
        views=VIEWS if frames_dir is not None else (),
        film=take.track() if take is not None else None,
    )
