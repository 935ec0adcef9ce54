"""Keyframes are read at rest: the recorder lets a just-released object land before it reads the scene."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from nesycr.env.demonstration.recording import REST_CHECK_STEPS, REST_WAIT, STILL_LOOKS, come_to_rest, moving_parts
from nesycr.env.interfaces import ObjectKind, SceneObject
from nesycr.env.rules import REST_SPEED

OBJECTS = {
    "floor": SceneObject("floor", ObjectKind.FLOOR, "floor", ()),
    "lemon": SceneObject("lemon", ObjectKind.FRUIT, "lemon", ()),
    "red_cube": SceneObject("red_cube", ObjectKind.CUBE, "red_cube", ()),
    "hinge_body": SceneObject("hinge_body", ObjectKind.HINGE_BODY, "hinge_body", ()),
    "hinge_lid": SceneObject("hinge_lid", ObjectKind.HINGE_LID, "hinge_lid", (), joint="hinge"),
}


@dataclass
class SteppingWorld:
    """Each part's speed is a function of the step count."""

    speed: dict[str, Callable[[int], float]] = field(default_factory=dict)
    held: str | None = None
    step_count: int = 0
    timestep: float = 0.004
    object_names: tuple[str, ...] = tuple(OBJECTS)

    def scene_object(self, name: str) -> SceneObject:
        return OBJECTS[name]

    def linear_speed(self, name: str) -> float:
        return self.speed.get(name, lambda _: 0.0)(self.step_count)

    def step(self, n: int = 1) -> None:
        self.step_count += n


def test_the_parts_watched_are_free_objects_and_jointed_links() -> None:
    assert moving_parts(SteppingWorld()) == ("lemon", "red_cube", "hinge_lid")  # type: ignore[arg-type]


def test_a_still_scene_costs_only_the_looks() -> None:
    world = SteppingWorld()
    assert come_to_rest(world, moving_parts(world)) == (STILL_LOOKS - 1) * REST_CHECK_STEPS  # type: ignore[arg-type]


def test_a_falling_fruit_is_waited_for_and_one_slow_moment_does_not_end_the_wait() -> None:
    bounce_top = 40

    def lemon(step: int) -> float:
        return 0.0 if step == bounce_top else (1.0 if step < 200 else 0.0)

    world = SteppingWorld(speed={"lemon": lemon})
    taken = come_to_rest(world, moving_parts(world))  # type: ignore[arg-type]
    assert 200 <= taken <= 200 + STILL_LOOKS * REST_CHECK_STEPS
    assert world.linear_speed("lemon") <= REST_SPEED


def test_what_the_hand_holds_may_move_and_a_scene_that_never_settles_is_read_after_the_wait() -> None:
    world = SteppingWorld(speed={"red_cube": lambda _: 1.0}, held="red_cube")
    assert come_to_rest(world, moving_parts(world)) == (STILL_LOOKS - 1) * REST_CHECK_STEPS  # type: ignore[arg-type]
    world = SteppingWorld(speed={"hinge_lid": lambda _: 1.0})
    taken = come_to_rest(world, moving_parts(world))  # type: ignore[arg-type]
    assert taken == round(REST_WAIT / world.timestep)


def test_a_cube_dropped_in_the_simulator_is_read_once_it_has_landed() -> None:
    import mujoco

    from nesycr.embodiment import Embodiment
    from nesycr.env.config import ScenarioSide, Side, SubtaskConfig
    from nesycr.env.mujoco.scene import build_scenario
    from nesycr.env.mujoco.world import World
    from nesycr.env.rules import FLOOR_TOP

    task = SubtaskConfig(task="pick_place", variant=0, obst_level=0, multi_level=0)
    side = ScenarioSide(0, Side.SOURCE, 0, (task,), Embodiment.GRIPPER, False)
    world = World(build_scenario(side))
    cube = next(n for n in world.object_names if n.endswith("_cube"))
    joint = world.model.body(world.scene_object(cube).body).jntadr[0]
    world.data.qpos[world.model.jnt_qposadr[joint] + 2] += 0.05
    mujoco.mj_forward(world.model, world.data)
    taken = come_to_rest(world, moving_parts(world))
    assert 0 < taken < round(REST_WAIT / world.timestep)
    assert world.linear_speed(cube) <= REST_SPEED
    assert abs(float(world.aabb(cube)[0, 2]) - FLOOR_TOP) < 0.003
