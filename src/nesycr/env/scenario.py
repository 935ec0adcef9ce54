"""One side of an episode, set up and running: scene, world, success checks and primitive API.

Recording a demonstration and running a program in the bench start from the same setup,
so it lives here once; so does the end of a run, when the scene comes to rest under the
checks and every subtask's outcome is read. This is also the one place that picks the
simulator (`nesycr.env.mujoco`): a second backend is chosen here.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

from PIL import Image

from nesycr.env.api import PrimitiveAPI
from nesycr.env.config import ScenarioSide
from nesycr.env.film import FilmTrack, write_mp4
from nesycr.env.mujoco.film import FilmRenderer
from nesycr.env.mujoco.scene import Scene, build_scenario
from nesycr.env.mujoco.world import World
from nesycr.env.observer import observe
from nesycr.env.stage import FILM_CAMERAS, OVERVIEW, tagged_names
from nesycr.env.tasks.base import Outcome
from nesycr.env.tasks.composite import CompositeTracker
from nesycr.symbolic.atoms import State

FINAL_STEPS = 100
FINAL_ROUNDS = 5
"""After the last call the checks run in rounds of FINAL_STEPS (facts §3.5) until every subtask
has resolved, FINAL_ROUNDS at most. The reference stops after two rounds but has no speed check
for sweep and prismatic; here every goal object must be at rest, and a piece that toppled into
its tray can take a second to stop rolling."""


@dataclass
class LiveScenario:
    """A built side: the world runs, the tracker checks the subtasks, the API drives the robot."""

    side: ScenarioSide
    scene: Scene
    world: World
    tracker: CompositeTracker
    api: PrimitiveAPI

    def observe(self) -> State:
        """The observer's symbolic state now, with the embodiment atom where the side shows it."""
        return observe(self.world, embodiment_atom=self.side.embodiment_atom)

    def judge(self) -> tuple[tuple[str, Outcome], ...]:
        """Let the scene come to rest under the checks, then read (and latch) every subtask's result."""
        for _ in range(FINAL_ROUNDS):
            self.world.step(FINAL_STEPS)
            if self.tracker.done:
                break
        return self.tracker.finalize()

    def render(self) -> dict[str, bytes]:
        """`{view: PNG, view_tagged: PNG}` of the world as it is now."""
        views = self.world.views()
        try:
            return views.pngs(tagged_names(self.world))
        finally:
            views.close()


STILL_QUALITY = 88
"""JPEG quality of the keyframe stills: a page of forty keyframes stays near a megabyte."""


def write_film(
    side: ScenarioSide, track: FilmTrack, folder: Path, stem: str, *, world: World | None = None
) -> dict[str, Path]:
    """`<stem>_<camera>.mp4` from every film camera and `<stem>_keyframe_<i>.jpg` for each mark.

    `world` is the side's live world when there is one; otherwise the side is built again
    (deterministic, so the track fits it) and compiled, without settling.
    """
    folder.mkdir(parents=True, exist_ok=True)
    compiled = world.model if world is not None else build_scenario(side).spec.compile()
    written: dict[str, Path] = {}
    with FilmRenderer(compiled) as renderer:
        for camera in FILM_CAMERAS:
            path = folder / f"{stem}_{camera}.mp4"
            write_mp4(path, renderer.frames(track, camera), track.fps)
            written[path.stem] = path
        for index, rgb in enumerate(renderer.stills(track, OVERVIEW.name)):
            path = folder / f"{stem}_keyframe_{index:02d}.jpg"
            buffer = io.BytesIO()
            Image.fromarray(rgb, mode="RGB").save(buffer, format="JPEG", quality=STILL_QUALITY)
            path.write_bytes(buffer.getvalue())
            written[path.stem] = path
    return written


def open_scenario(side: ScenarioSide) -> LiveScenario:
    """Build `side`, settle it, and attach the success checks and the primitive API."""
    scene = build_scenario(side)
    world = World(scene)
    tracker = CompositeTracker(scene.tasks)
    world.add_check_hook(tracker.update)
    return LiveScenario(side=side, scene=scene, world=world, tracker=tracker, api=PrimitiveAPI(world))


def render_initial_views(side: ScenarioSide, folder: Path, *, prefix: str = "") -> list[Path]:
    """Render the settled initial scene of `side`: `<prefix>_<view>.png` and `..._<view>_tagged.png`."""
    folder.mkdir(parents=True, exist_ok=True)
    stem = f"{prefix}_" if prefix else ""
    written: list[Path] = []
    for key, png in open_scenario(side).render().items():
        path = folder / f"{stem}{key}.png"
        path.write_bytes(png)
        written.append(path)
    return written
