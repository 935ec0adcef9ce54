"""Build one episode side's scene: table, subtasks at their composite offsets, cameras, robot.

`build_scene` returns a frozen `Scene` holding the MuJoCo spec (not yet compiled) and one
`SceneObject` per named object, `floor` first, then each subtask's objects in the
reference's insertion order. Layout depends only on each subtask's variant and the
episode id, as in the reference; `seed` is the episode's seed for everything else that is
random (for instance the expert's placement noise, through `Scene.rng`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import mujoco
import numpy as np

from nesycr.embodiment import Embodiment
from nesycr.env.config import ScenarioSide, SubtaskConfig
from nesycr.env.geometry import quat_of
from nesycr.env.interfaces import ObjectKind, SceneObject
from nesycr.env.layout import lay_out
from nesycr.env.mujoco.bodies import add_to_spec
from nesycr.env.mujoco.panda import add_panda, add_welds
from nesycr.env.objects import Placed
from nesycr.env.stage import CAMERAS, FLOOR_BOX, IMAGE_SIZE, PEDESTAL_BOX, ROBOT_BASE
from nesycr.env.tasks.base import Task
from nesycr.env.tasks.composite import composite_instruction
from nesycr.errors import EnvError


@dataclass(frozen=True)
class Scene:
    spec: mujoco.MjSpec
    objects: tuple[SceneObject, ...]
    tasks: tuple[Task, ...]
    instruction: str
    embodiment: Embodiment
    camera_names: tuple[str, ...]
    seed: int
    episode_id: int = 0
    initial_joints: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    """Initial lid and drawer values (also each joint's qpos0, so a MuJoCo reset restores them)."""
    placed: tuple[Placed, ...] = ()
    """Every object tree with its pose, floor excluded: the layout as data."""

    @property
    def object_names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.objects)

    def rng(self) -> np.random.Generator:
        """A fresh generator for this episode and seed: the same draws on every call."""
        return np.random.default_rng([self.seed, self.episode_id])


def look_at_quat(pos: Sequence[float], target: Sequence[float]) -> tuple[float, float, float, float]:
    """Orientation of a MuJoCo camera (looking along its -z, +y up) at `pos` facing `target`."""
    forward = np.asarray(target, dtype=float) - np.asarray(pos, dtype=float)
    forward /= np.linalg.norm(forward)
    z = -forward
    x = np.cross((0.0, 0.0, 1.0), z)
    if np.linalg.norm(x) < 1e-9:
        raise EnvError(f"camera at {tuple(pos)} looks straight down at {tuple(target)}: give it a tilt")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return quat_of(np.column_stack([x, y, z]))


def _add_box(
    body: mujoco.MjsBody, name: str, box: tuple[tuple[float, ...], tuple[float, ...]], rgba: Sequence[float]
) -> None:
    lo, hi = np.asarray(box[0]), np.asarray(box[1])
    body.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=((lo + hi) / 2).tolist(),
        size=((hi - lo) / 2).tolist(),
        rgba=list(rgba),
    )


def _add_stage(spec: mujoco.MjSpec) -> SceneObject:
    """Ground plane, table-top box `floor`, robot pedestal, lights and the three cameras."""
    world = spec.worldbody
    world.add_geom(
        name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3.0, 3.0, 0.1], rgba=[0.55, 0.55, 0.58, 1.0]
    )
    floor = world.add_body(name="floor")
    _add_box(floor, "floor/0", FLOOR_BOX, (0.72, 0.66, 0.56, 1.0))
    _add_box(world, "pedestal", PEDESTAL_BOX, (0.30, 0.30, 0.32, 1.0))
    # even light for the three views: an overhead key no brighter than the fills from the front
    # and the back, and a dim headlight, so the top view is not washed out nor the others dark
    lights = (
        ("key", (0.5, 0.0, 3.0), (0.0, 0.0, -1.0), True),
        ("fill", (1.5, 0.5, 2.0), (-0.5, -0.2, -0.8), False),
        ("back_fill", (-0.6, 0.0, 1.5), (0.8, 0.0, -0.6), False),
    )
    for name, pos, direction, shadow in lights:
        world.add_light(
            name=name, pos=list(pos), dir=list(direction), castshadow=shadow, diffuse=[0.3] * 3, specular=[0.05] * 3
        )
    spec.visual.headlight.ambient = [0.25] * 3
    spec.visual.headlight.diffuse = [0.2] * 3
    for cam in CAMERAS:
        world.add_camera(
            name=cam.name,
            pos=list(cam.pos),
            quat=list(look_at_quat(cam.pos, cam.target)),
            fovy=cam.fovy,
            resolution=[IMAGE_SIZE, IMAGE_SIZE],
        )
    spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, IMAGE_SIZE)
    spec.visual.global_.offheight = max(spec.visual.global_.offheight, IMAGE_SIZE)
    return SceneObject("floor", ObjectKind.FLOOR, "floor", ("floor/0",))


def _joint_values(placed: Sequence[Placed]) -> dict[str, float]:
    values: dict[str, float] = {}
    for p in placed:
        for link in p.root.walk():
            if link.joint is not None:
                values[link.joint.name] = p.joint_value(link.joint)
    return values


def build_scene(
    subtasks: Sequence[SubtaskConfig],
    episode_id: int,
    embodiment: Embodiment | str,
    *,
    seed: int = 0,
    with_robot: bool = True,
) -> Scene:
    """The scene of one episode side. `with_robot=False` leaves the robot out (layout checks)."""
    ee = Embodiment.parse(embodiment)
    layout = lay_out(subtasks, episode_id, ee, seed)
    tasks = layout.tasks
    spec = mujoco.MjSpec()
    spec.modelname = f"nesycr_episode_{episode_id}"
    spec.compiler.degree = False
    objects = [_add_stage(spec)]
    placed = [p for task in tasks for p in task.placed]
    for p in placed:
        objects.extend(add_to_spec(spec, p, layout.physics))
    if with_robot:
        handles = add_panda(spec, ee, ROBOT_BASE)
        add_welds(spec, handles.tool_body, [o.body for o in objects if o.kind.movable])
    return Scene(
        spec=spec,
        objects=tuple(objects),
        tasks=tasks,
        instruction=composite_instruction(tasks),
        embodiment=ee,
        camera_names=tuple(c.name for c in CAMERAS),
        seed=seed,
        episode_id=episode_id,
        initial_joints=MappingProxyType(_joint_values(placed)),
        placed=tuple(placed),
    )


def build_scenario(scenario: ScenarioSide, *, with_robot: bool = True) -> Scene:
    """`build_scene` for one side of a configured episode."""
    return build_scene(
        scenario.subtasks,
        scenario.episode_id,
        scenario.embodiment,
        seed=scenario.seed,
        with_robot=with_robot,
    )
