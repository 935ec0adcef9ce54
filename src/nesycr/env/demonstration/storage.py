"""A demonstration on disk: one folder per demonstration, a validated manifest and PNG frames.

A demonstration folder::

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

`film.npz`, when the demonstration was recorded for a film, holds its `FilmTrack`: the joint
positions at the film rate and at each keyframe, from which `nesycr.env.scenario.write_film`
renders the videos. Images are PNG (lossless), 384x384 RGB. Paths in the manifest are relative to the folder.
A collection of demonstrations (`nesycr collect`, the bench's `--demo-dir`) keeps each in
`<root>/<config>/episode_<id>_<side>_seed_<seed>/`: `demonstration_folder` names it.
"""

from __future__ import annotations

import dataclasses
import json
import re
import shutil
from pathlib import Path
from typing import Literal as TypingLiteral

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from nesycr.embodiment import Embodiment
from nesycr.env.config import ScenarioSide, Side, SubtaskConfig
from nesycr.env.demonstration.types import Demonstration, ExpertResult, Keyframe, ObjectState
from nesycr.env.film import FilmTrack
from nesycr.errors import DemonstrationError, EnvError, SymbolicError
from nesycr.symbolic.atoms import Atom

FORMAT = "nesycr-demonstration"
VERSION = 1
MANIFEST = "manifest.json"
FILM = "film.npz"


def demonstration_folder(root: Path | str, config_name: str, episode_id: int, side: Side, seed: int) -> Path:
    """Where a collection keeps the demonstration of one side of one episode under one seed."""
    return Path(root) / config_name / f"episode_{episode_id}_{side.value}_seed_{seed}"


def is_saved(folder: Path) -> bool:
    """Whether `folder` holds a saved demonstration (its manifest)."""
    return (folder / MANIFEST).is_file()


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
        expert=_ExpertModel.model_validate(dataclasses.asdict(result)),
        views=list(demo.views),
        keyframes=keyframes,
    )
    if demo.film is not None:
        demo.film.save(folder / FILM)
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
    try:
        film = FilmTrack.load(folder / FILM) if (folder / FILM).is_file() else None
    except EnvError as error:
        raise DemonstrationError(str(error)) from error
    if film is not None and len(film.marks) != len(keyframes):
        raise DemonstrationError(
            f"{folder / FILM} marks {len(film.marks)} keyframes but the manifest has {len(keyframes)}: "
            "delete the folder and record the demonstration again"
        )
    return Demonstration(
        instruction=manifest.instruction,
        objects=tuple(manifest.objects),
        keyframes=keyframes,
        result=ExpertResult(**{k: tuple(v) if isinstance(v, list) else v for k, v in expert.model_dump().items()}),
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
        film=film,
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
