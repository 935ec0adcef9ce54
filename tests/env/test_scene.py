"""Real scenes in MuJoCo: they compile, settle, show the expected initial state, and the
lid and drawers move when their handle is pulled."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.config import SubtaskConfig
from nesycr.env.mujoco.scene import CAMERAS, build_scene, look_at_quat
from nesycr.env.observer import observe
from nesycr.env.rules import is_closed, is_open
from nesycr.env.tasks import PickPlaceTask, SweepTask
from tests.env.scene_view import SceneView

SETTLE = 300


def scene_of(
    *specs: tuple[str, int, int, int],
    episode: int = 0,
    with_robot: bool = False,
    embodiment: Embodiment = Embodiment.GRIPPER,
):
    subs = [SubtaskConfig(task=t, variant=v, obst_level=o, multi_level=m) for t, v, o, m in specs]
    return build_scene(subs, episode, embodiment, with_robot=with_robot)


def state(view: SceneView) -> set[str]:
    return {str(a) for a in observe(view, embodiment_atom=False)}


def test_scene_objects_floor_first_and_in_reference_order() -> None:
    scene = scene_of(("put_in_hinge", 0, 0, 0), ("pick_place", 0, 0, 0))
    names = scene.object_names
    assert names[0] == "floor"
    assert names[1:4] == ("hinge_body", "hinge_lid", "hinge_handle")
    assert names[5] == "toy_box"
    assert scene.camera_names == ("top", "front", "back")
    assert scene.instruction == " ".join(t.instruction for t in scene.tasks)
    assert scene.initial_joints == {"hinge_lid/joint": 0.785}


def test_pick_place_obst1_observes_the_stack_after_settling() -> None:
    scene = scene_of(("pick_place", 1, 1, 0))
    view = SceneView(scene, SETTLE)
    (task,) = scene.tasks
    assert isinstance(task, PickPlaceTask)
    low, high = task.stack
    got = state(view)
    assert f"(OnTopOf {high} {low})" in got
    assert f"(OnTopOf {low} floor)" in got
    assert "(OnTopOf toy_box floor)" in got
    assert all(view.linear_speed(c) < 0.02 for c in task.goal_objects)


def test_sweep_obst1_piece_rests_in_the_wrong_tray() -> None:
    scene = scene_of(("sweep", 1, 1, 2))
    view = SceneView(scene, SETTLE)
    (task,) = scene.tasks
    assert isinstance(task, SweepTask)
    (wrong,) = task.misplaced
    other = "right_chess_box" if wrong.startswith("white") else "left_chess_box"
    got = state(view)
    assert f"(InsideOf {wrong} {other})" in got
    for piece in set(task.goal_objects) - {wrong}:
        assert f"(OnTopOf {piece} board)" in got


@pytest.mark.parametrize(("obst", "closed"), [(0, False), (1, True), (2, True)])
def test_hinge_lid_initial_state(obst: int, closed: bool) -> None:
    scene = scene_of(("put_in_hinge", 1, obst, 1))
    view = SceneView(scene, SETTLE)
    got = state(view)
    assert ("(Closed hinge_lid)" in got) is closed
    assert ("(Open hinge_lid)" in got) is not closed
    if obst == 2:
        (task,) = scene.tasks
        assert f"(OnTopOf {task.fruit_on_lid} hinge_lid)" in got


@pytest.mark.parametrize("obst", [0, 1, 2])
def test_prismatic_initial_state(obst: int) -> None:
    scene = scene_of(("put_in_prismatic", 2, obst, 2), episode=1)
    view = SceneView(scene, SETTLE)
    got = state(view)
    assert ("(Open bottom_drawer)" in got) is (obst == 0)
    assert ("(Closed bottom_drawer)" in got) is (obst != 0)
    assert ("(Open top_drawer)" in got) is (obst == 2)
    assert ("(OnTopOf top_drawer bottom_drawer_handle)" in got) is (obst == 2)
    (task,) = scene.tasks
    for cyl in task.goal_objects:
        assert f"(OnTopOf {cyl} drawer_body)" in got


def pull(view: SceneView, handle: str, force: np.ndarray, steps: int) -> None:
    body = view.model.body(handle).id
    view.data.xfrc_applied[body, :3] = force
    view.step(steps)
    view.data.xfrc_applied[body, :3] = 0.0


def test_lid_opens_and_closes_by_its_handle() -> None:
    scene = scene_of(("put_in_hinge", 0, 1, 0))
    view = SceneView(scene, 50)
    rng = view.joint_range("hinge_lid")
    assert is_closed(view.joint_position("hinge_lid"), rng)
    pull(view, "hinge_handle", np.array([0.0, 0.0, 6.0]), 1000)
    assert is_open(view.joint_position("hinge_lid"), rng)
    pull(view, "hinge_handle", np.array([-6.0, 0.0, -6.0]), 1000)
    view.step(200)
    assert is_closed(view.joint_position("hinge_lid"), rng)


@pytest.mark.parametrize(("oy", "outward"), [(0.2, -1.0), (-0.2, 1.0)])
def test_drawer_opens_and_closes_by_its_handle(oy: float, outward: float) -> None:
    scene = scene_of(("pick_place", 0, 0, 0), ("put_in_prismatic", 0, 1, 0), episode=0)
    (prismatic,) = [t for t in scene.tasks if t.name == "put_in_prismatic"]
    if prismatic.offset[1] != oy:
        scene = scene_of(("pick_place", 0, 0, 0), ("put_in_prismatic", 0, 1, 0), episode=1)
        (prismatic,) = [t for t in scene.tasks if t.name == "put_in_prismatic"]
    assert prismatic.offset[1] == oy
    view = SceneView(scene, 50)
    rng = view.joint_range("bottom_drawer")
    assert is_closed(view.joint_position("bottom_drawer"), rng)
    pull(view, "bottom_drawer_handle", np.array([0.0, 8.0 * outward, 0.0]), 500)
    assert is_open(view.joint_position("bottom_drawer"), rng)
    pull(view, "bottom_drawer_handle", np.array([0.0, -8.0 * outward, 0.0]), 500)
    assert is_closed(view.joint_position("bottom_drawer"), rng)


def test_cameras_look_at_their_targets() -> None:
    for cam in CAMERAS:
        quat = np.array(look_at_quat(cam.pos, cam.target))
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, quat)
        forward = -rot.reshape(3, 3)[:, 2]
        expected = np.subtract(cam.target, cam.pos)
        assert np.allclose(forward, expected / np.linalg.norm(expected))


@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_full_scene_with_robot_compiles(embodiment: Embodiment) -> None:
    scene = scene_of(
        ("pick_place", 0, 2, 2),
        ("sweep", 0, 2, 2),
        ("put_in_hinge", 0, 2, 2),
        ("put_in_prismatic", 0, 2, 2),
        with_robot=True,
        embodiment=embodiment,
    )
    model = scene.spec.compile()
    movable = [o for o in scene.objects if o.kind.movable]
    assert model.neq >= len(movable)
    assert model.joint("hinge_lid/joint").qpos0[0] == pytest.approx(-0.785)
    assert model.cam_resolution[model.camera("top").id].tolist() == [384, 384]


def test_world_observes_the_initial_state_with_the_robot() -> None:
    from nesycr.env.mujoco.world import World

    scene = scene_of(("pick_place", 1, 1, 0), ("put_in_hinge", 1, 1, 0), with_robot=True, embodiment=Embodiment.SUCTION)
    world = World(scene)
    got = {str(a) for a in observe(world, embodiment_atom=True)}
    (task, _) = scene.tasks
    low, high = task.stack
    assert {"(VacuumInactive)", "(VacuumSuction)", "(Closed hinge_lid)", f"(OnTopOf {high} {low})"} <= got
    assert all(world.linear_speed(n) < 0.02 for n in world.object_names)


def test_scene_rng_is_seeded_by_episode_and_seed() -> None:
    first = scene_of(("sweep", 0, 0, 0), episode=3)
    again = scene_of(("sweep", 0, 0, 0), episode=3)
    assert first.rng().uniform(size=3).tolist() == again.rng().uniform(size=3).tolist()
    other = build_scene([first.tasks[0].config], 3, "gripper", seed=1, with_robot=False)
    assert other.rng().uniform(size=3).tolist() != first.rng().uniform(size=3).tolist()
    assert [p.pos for p in again.placed] == [p.pos for p in first.placed]
    # Seed 0 is the reference layout; another seed varies it (tests/env/test_variation.py).
    assert [p.pos for p in other.placed] != [p.pos for p in first.placed]


def test_build_scenario_takes_the_side_robot() -> None:
    from nesycr.env.config import EpisodeConfig, Side
    from nesycr.env.mujoco.scene import build_scenario

    sub = {"task": "pick_place", "variant": 0, "obst_level": 0, "multi_level": 0}
    ep = EpisodeConfig.model_validate(
        {"episode_id": 2, "source_subtasks": [sub], "target_subtasks": [sub], "ee_type": "gripper"}
    )
    target = build_scenario(ep.side(Side.TARGET, seed=1), with_robot=False)
    assert target.embodiment is Embodiment.SUCTION and target.seed == 1
