"""A recorded demonstration: recording it with the scripted expert, and its on-disk format.

A demonstration is what the scripted expert leaves behind in one side (source or target)
of one episode: a keyframe at reset and one after every successful primitive call (the
API's keyframe hook), each with the object states, the observer's symbolic state and
(optionally) the three views plus their name-tagged copies. The success checks run every
30 steps during the whole run, as the benchmark's do, and the expert's outcome travels
with the demonstration: a run that raised or left a subtask short is recorded as failed,
with the reason, and can never pass for a good demonstration.

On disk a demonstration is a folder::

    manifest.json
    frames/top/0.png  frames/top_tagged/0.png  frames/front/0.png ...  (one per keyframe)

`manifest.json` (format "nesycr-demonstration", version 1) holds::

    instruction, objects (scene objects, insertion order), embodiment ("gripper"/"suction"),
    config {config_name, episode_id, side, seed, embodiment_atom,
            subtasks [{task, variant, obst_level, multi_level}]},
    expert {success, subtask_results [[task, outcome]], goal_label, goal_sequence, error,
            sim_steps, sim_seconds, wall_seconds},
    views ["top", "front", "back"] (empty when recorded without images),
    keyframes [{index, action, sim_step, state ["(OnTopOf red_cube floor)", ...],
                objects {name: {pos [x,y,z], bbox [[min],[max]], joint q or null}},
                images {"top": "frames/top/0.png", "top_tagged": ..., ...}}]

Images are PNG (lossless), 384x384 RGB. Paths in the manifest are relative to the folder.
"""

from __future__ import annotations

import json
import re
import shutil
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal as TypingLiteral

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from nesycr.embodiment import Embodiment
from nesycr.env.api import ActionCall, PrimitiveAPI
from nesycr.env.config import ScenarioSide, Side, SubtaskConfig
from nesycr.env.expert import run_expert
from nesycr.env.observer import observe
from nesycr.env.render import VIEWS, Renderer, world_centres
from nesycr.env.scene import build_scenario
from nesycr.env.tasks.base import Outcome
from nesycr.env.tasks.composite import CompositeTracker
from nesycr.env.world import World
from nesycr.errors import DemonstrationError, NesycrError, SymbolicError
from nesycr.symbolic.atoms import Atom, State

FORMAT = "nesycr-demonstration"
VERSION = 1
MANIFEST = "manifest.json"
RESET_ACTION = "reset"

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class ObjectState:
    """Where one object is: its AABB centre and box, and its joint value for lids and drawers."""

    pos: Vec3
    bbox: tuple[Vec3, Vec3]
    joint: float | None = None


@dataclass(frozen=True)
class Keyframe:
    """The world right after one primitive call (or at reset, index 0)."""

    index: int
    action: str
    """The call as Python text, e.g. "move_gripper_to('red_cube', depth=0.015)"; "reset" for index 0."""
    sim_step: int
    objects: Mapping[str, ObjectState]
    state: State
    images: Mapping[str, Path] = field(default_factory=dict)
    """View name ("top", "top_tagged", ...) to the PNG file; empty when recorded without images."""

    def png(self, view: str, *, tagged: bool = False) -> bytes:
        key = f"{view}_tagged" if tagged else view
        if key not in self.images:
            raise DemonstrationError(
                f"keyframe {self.index} has no {key!r} image (it has {sorted(self.images)}): "
                "record the demonstration with images (render=True)"
            )
        return self.images[key].read_bytes()


@dataclass(frozen=True)
class ExpertResult:
    """How the expert's run ended, as the success checks saw it."""

    success: bool
    """Every subtask full_success and no error: only then is the demonstration a good one."""
    subtask_results: tuple[tuple[str, str], ...]
    """(task, outcome) in the order the subtasks resolved; outcome full_success/partial_success/fail."""
    goal_label: tuple[str, ...]
    goal_sequence: tuple[str, ...]
    error: str | None
    sim_steps: int
    sim_seconds: float
    wall_seconds: float


@dataclass(frozen=True)
class Demonstration:
    """The expert's run in one side of one episode: keyframes, outcome and where it came from."""

    instruction: str
    objects: tuple[str, ...]
    keyframes: tuple[Keyframe, ...]
    result: ExpertResult
    config: ScenarioSide
    config_name: str | None = None
    """The config file the episode came from (e.g. "obst_low"), None for a hand-made side."""
    views: tuple[str, ...] = ()

    @property
    def embodiment(self) -> Embodiment:
        return self.config.embodiment

    @property
    def states(self) -> tuple[State, ...]:
        return tuple(k.state for k in self.keyframes)

    @property
    def actions(self) -> tuple[str, ...]:
        """The primitive calls, one per transition between consecutive keyframes."""
        return tuple(k.action for k in self.keyframes[1:])


# --- the manifest as validated data ------------------------------------------------------------


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class _ObjectModel(_Strict):
    pos: tuple[float, float, float]
    bbox: tuple[tuple[float, float, float], tuple[float, float, float]]
    joint: float | None = None


class _KeyframeModel(_Strict):
    index: int = Field(ge=0)
    action: str = Field(min_length=1)
    sim_step: int = Field(ge=0)
    state: list[str]
    objects: dict[str, _ObjectModel]
    images: dict[str, str] = Field(default_factory=dict)


class _ExpertModel(_Strict):
    success: bool
    subtask_results: list[tuple[str, str]]
    goal_label: list[str]
    goal_sequence: list[str]
    error: str | None
    sim_steps: int = Field(ge=0)
    sim_seconds: float = Field(ge=0)
    wall_seconds: float = Field(ge=0)


class _ConfigModel(_Strict):
    config_name: str | None = None
    episode_id: int = Field(ge=0)
    side: Side
    seed: int = 0
    embodiment_atom: bool
    subtasks: list[SubtaskConfig] = Field(min_length=1)


class _Manifest(_Strict):
    format: TypingLiteral["nesycr-demonstration"]
    version: TypingLiteral[1]
    instruction: str
    objects: list[str]
    embodiment: Embodiment
    config: _ConfigModel
    expert: _ExpertModel
    views: list[str]
    keyframes: list[_KeyframeModel]


_ATOM_TEXT = re.compile(r"^\(\s*([^\s()]+)((?:\s+[^\s()]+)*)\s*\)$")


def atom_from_text(text: str) -> Atom:
    """Parse the printed form of a ground atom, "(OnTopOf red_cube floor)"."""
    match = _ATOM_TEXT.match(text.strip())
    if not match:
        raise DemonstrationError(f"{text!r} is not an atom: write it as (Predicate arg ...)")
    try:
        return Atom(match.group(1), tuple(match.group(2).split()))
    except SymbolicError as error:
        raise DemonstrationError(f"{text!r} is not a valid atom: {error}") from None


# --- save and load --------------------------------------------------------------------------------


def frame_path(view: str, index: int) -> str:
    """Where a keyframe's image lives inside a demonstration folder (relative path)."""
    return f"frames/{view}/{index}.png"


def save(demo: Demonstration, folder: Path | str) -> Path:
    """Write the manifest and the frames into `folder` (created if needed); returns the manifest path.

    Images already at their place in `folder` (the recorder renders straight into it) stay;
    images elsewhere are copied in.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    keyframes = []
    for keyframe in demo.keyframes:
        images = {}
        for view, source in keyframe.images.items():
            relative = frame_path(view, keyframe.index)
            destination = folder / relative
            if not source.is_file():
                raise DemonstrationError(
                    f"keyframe {keyframe.index}: image {source} does not exist; re-record it"
                )
            if source.resolve() != destination.resolve():
                destination.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(source, destination)
            images[view] = relative
        keyframes.append(
            _KeyframeModel(
                index=keyframe.index,
                action=keyframe.action,
                sim_step=keyframe.sim_step,
                state=sorted(str(a) for a in keyframe.state),
                objects={
                    name: _ObjectModel(pos=o.pos, bbox=o.bbox, joint=o.joint)
                    for name, o in keyframe.objects.items()
                },
                images=images,
            )
        )
    result = demo.result
    manifest = _Manifest(
        format=FORMAT,
        version=VERSION,
        instruction=demo.instruction,
        objects=list(demo.objects),
        embodiment=demo.embodiment,
        config=_ConfigModel(
            config_name=demo.config_name,
            episode_id=demo.config.episode_id,
            side=demo.config.side,
            seed=demo.config.seed,
            embodiment_atom=demo.config.embodiment_atom,
            subtasks=list(demo.config.subtasks),
        ),
        expert=_ExpertModel(
            success=result.success,
            subtask_results=list(result.subtask_results),
            goal_label=list(result.goal_label),
            goal_sequence=list(result.goal_sequence),
            error=result.error,
            sim_steps=result.sim_steps,
            sim_seconds=result.sim_seconds,
            wall_seconds=result.wall_seconds,
        ),
        views=list(demo.views),
        keyframes=keyframes,
    )
    path = folder / MANIFEST
    temporary = path.with_suffix(".json.tmp")
    temporary.write_text(json.dumps(manifest.model_dump(mode="json"), indent=1) + "\n", encoding="utf-8")
    temporary.replace(path)
    return path


def load(folder: Path | str) -> Demonstration:
    """Read a demonstration folder; every problem is a DemonstrationError naming the file and field."""
    folder = Path(folder)
    path = folder / MANIFEST
    if not path.is_file():
        raise DemonstrationError(
            f"{folder} is not a demonstration: {MANIFEST} is missing (record one with `nesycr collect`)"
        )
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as error:
        raise DemonstrationError(
            f"{path}: not valid JSON at line {error.lineno}, column {error.colno}: {error.msg}"
        ) from None
    try:
        manifest = _Manifest.model_validate(raw)
    except ValidationError as error:
        problems = "; ".join(
            f"{'.'.join(str(p) for p in issue['loc'])}: {issue['msg']}" for issue in error.errors()[:5]
        )
        raise DemonstrationError(f"{path} does not validate: {problems}") from None
    keyframes = tuple(
        _keyframe(path, folder, i, k, set(manifest.objects)) for i, k in enumerate(manifest.keyframes)
    )
    expert = manifest.expert
    config = manifest.config
    return Demonstration(
        instruction=manifest.instruction,
        objects=tuple(manifest.objects),
        keyframes=keyframes,
        result=ExpertResult(
            success=expert.success,
            subtask_results=tuple(expert.subtask_results),
            goal_label=tuple(expert.goal_label),
            goal_sequence=tuple(expert.goal_sequence),
            error=expert.error,
            sim_steps=expert.sim_steps,
            sim_seconds=expert.sim_seconds,
            wall_seconds=expert.wall_seconds,
        ),
        config=ScenarioSide(
            episode_id=config.episode_id,
            side=config.side,
            seed=config.seed,
            subtasks=tuple(config.subtasks),
            embodiment=manifest.embodiment,
            embodiment_atom=config.embodiment_atom,
        ),
        config_name=config.config_name,
        views=tuple(manifest.views),
    )


def _keyframe(path: Path, folder: Path, position: int, model: _KeyframeModel, objects: set[str]) -> Keyframe:
    where = f"{path}: keyframes[{position}]"
    if model.index != position:
        raise DemonstrationError(
            f"{where} has index {model.index}; keyframes must be numbered 0, 1, 2, ... in order"
        )
    unknown = sorted(set(model.objects) - objects)
    if unknown:
        raise DemonstrationError(
            f"{where} describes objects {unknown} that are not in the manifest's objects"
        )
    images = {}
    for view, relative in model.images.items():
        image = folder / relative
        if not image.is_file():
            raise DemonstrationError(f"{where}: image {relative!r} ({view}) is missing from {folder}")
        images[view] = image
    try:
        state = frozenset(atom_from_text(text) for text in model.state)
    except DemonstrationError as error:
        raise DemonstrationError(f"{where}.state: {error}") from None
    return Keyframe(
        index=model.index,
        action=model.action,
        sim_step=model.sim_step,
        objects={
            name: ObjectState(pos=o.pos, bbox=o.bbox, joint=o.joint) for name, o in model.objects.items()
        },
        state=state,
        images=images,
    )


# --- recording --------------------------------------------------------------------------------------

FINAL_STEPS = 100
FINAL_ROUNDS = 5
"""After the last call the checks run in rounds of FINAL_STEPS (facts §3.5) until every subtask
has resolved, FINAL_ROUNDS at most. The reference stops after two rounds but has no speed check
for sweep and prismatic; here every goal object must be at rest, and a piece that toppled into
its tray can take a second to stop rolling."""


def final_results(world: World, tracker: CompositeTracker) -> tuple[tuple[str, Outcome], ...]:
    """Let the scene come to rest under the checks, then read (and latch) every subtask's result."""
    for _ in range(FINAL_ROUNDS):
        world.step(FINAL_STEPS)
        if tracker.done:
            break
    return tracker.finalize()


class KeyframeRecorder:
    """Turns the world's current state into the next keyframe, rendering it when asked to."""

    def __init__(self, world: World, *, embodiment_atom: bool, frames_dir: Path | None) -> None:
        self.world = world
        self.embodiment_atom = embodiment_atom
        self.frames_dir = frames_dir
        self.renderer = Renderer(world.model) if frames_dir is not None else None
        self.keyframes: list[Keyframe] = []

    def __call__(self, call: ActionCall) -> None:
        """The API's keyframe hook: one keyframe after each successful action call."""
        self.snapshot(call.text)

    def snapshot(self, action: str) -> None:
        world = self.world
        index = len(self.keyframes)
        objects = {name: self._object_state(name) for name in world.object_names}
        images: dict[str, Path] = {}
        if self.renderer is not None and self.frames_dir is not None:
            centres = {name: state.pos for name, state in objects.items() if name != "floor"}
            for key, png in self.renderer.pngs(world.data, centres).items():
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
                state=observe(world, embodiment_atom=self.embodiment_atom),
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
) -> Demonstration:
    """Run the expert in `side` and return its demonstration (images under `frames_dir` if given).

    `rng` draws the expert's random choices; by default it is the scene's generator (seeded
    from the episode and the side's seed), so a recording is reproducible. Pass as
    `frames_dir` the folder you will `save` the demonstration into, and the frames are
    already where they belong. An expert error (any NesycrError) ends the run and is kept
    in `result.error`; the demonstration is then marked failed, never dropped.
    """
    started = time.perf_counter()
    scene = build_scenario(side)
    world = World(scene)
    tracker = CompositeTracker(scene.tasks)
    world.add_check_hook(tracker.update)
    recorder = KeyframeRecorder(world, embodiment_atom=side.embodiment_atom, frames_dir=frames_dir)
    api = PrimitiveAPI(world)
    try:
        recorder.snapshot(RESET_ACTION)
        api.keyframe_hook = recorder
        generator = rng if rng is not None else scene.rng()
        error: str | None = None
        try:
            expert(api, scene.tasks, side.embodiment, generator)
        except NesycrError as failure:
            error = f"{type(failure).__name__}: {failure}"
        resolved = final_results(world, tracker)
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
        instruction=scene.instruction,
        objects=world.object_names,
        keyframes=tuple(recorder.keyframes),
        result=result,
        config=side,
        config_name=config_name,
        views=VIEWS if frames_dir is not None else (),
    )


def render_initial_views(side: ScenarioSide, folder: Path, *, prefix: str = "") -> list[Path]:
    """Render the settled initial scene of `side`: `<prefix>_<view>.png` and `..._<view>_tagged.png`."""
    world = World(build_scenario(side))
    folder.mkdir(parents=True, exist_ok=True)
    stem = f"{prefix}_" if prefix else ""
    written: list[Path] = []
    with Renderer(world.model) as renderer:
        for key, png in renderer.pngs(world.data, world_centres(world)).items():
            path = folder / f"{stem}{key}.png"
            path.write_bytes(png)
            written.append(path)
    return written
