"""Recording in the simulator: keyframes per call, states, PNG views with tags, failures kept as failures."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from nesycr.embodiment import Embodiment
from nesycr.env.config import ScenarioSide, Side, SubtaskConfig
from nesycr.env.demonstration import RESET_ACTION, load, record_demonstration, save
from nesycr.env.mujoco.render import IMAGE_SIZE, VIEWS
from nesycr.env.mujoco.scene import build_scenario
from nesycr.env.mujoco.world import World
from nesycr.errors import MotionError
from nesycr.symbolic.atoms import Atom


def _side(task: str, embodiment: Embodiment, obst: int = 0) -> ScenarioSide:
    return ScenarioSide(
        episode_id=0,
        side=Side.SOURCE,
        seed=0,
        subtasks=(SubtaskConfig(task=task, variant=0, obst_level=obst, multi_level=0),),
        embodiment=embodiment,
        embodiment_atom=True,
    )


def test_recorded_pick_place_round_trips_with_views(tmp_path: Path) -> None:
    folder = tmp_path / "demo"
    demo = record_demonstration(_side("pick_place", Embodiment.GRIPPER), frames_dir=folder, config_name="obst_low")
    assert demo.result.success, demo.result
    assert demo.result.subtask_results == (("pick_place", "full_success"),)
    assert demo.result.goal_sequence == demo.result.goal_label
    assert demo.keyframes[0].action == RESET_ACTION
    assert [k.index for k in demo.keyframes] == list(range(len(demo.keyframes)))
    calls = [k.action.split("(")[0] for k in demo.keyframes[1:]]
    assert calls.count("close_gripper") == calls.count("open_gripper") == 3  # three cubes at multi_level 0
    first_cube = next(k for k in demo.keyframes if k.action == "close_gripper()")
    held = [a for a in first_cube.state if a.predicate == "GripperHolding"]
    assert len(held) == 1 and held[0].args[0].endswith("_cube")
    assert Atom("FingerGripper") in demo.keyframes[0].state
    final = demo.keyframes[-1].state
    for cube in demo.result.goal_label:
        assert Atom("InsideOf", (cube, "toy_box")) in final
        assert demo.keyframes[-1].objects[cube].joint is None
    save(demo, folder)
    loaded = load(folder)
    assert loaded.states == demo.states and loaded.result == demo.result and loaded.views == VIEWS
    for view in VIEWS:
        for tagged in (False, True):
            image = np.asarray(Image.open(io.BytesIO(loaded.keyframes[-1].png(view, tagged=tagged))))
            assert image.shape == (IMAGE_SIZE, IMAGE_SIZE, 3)
            assert image.std() > 10.0, f"{view} view is nearly blank"
        plain = np.asarray(Image.open(io.BytesIO(loaded.keyframes[0].png(view))))
        marked = np.asarray(Image.open(io.BytesIO(loaded.keyframes[0].png(view, tagged=True))))
        assert (plain != marked).any(), f"{view}: the tagged copy shows no tags"


def test_tags_name_every_object_of_a_real_scene_inside_the_image() -> None:
    world = World(build_scenario(_side("put_in_prismatic", Embodiment.SUCTION, obst=2)))
    names = [n for n in world.object_names if n != "floor"]
    with world.views() as renderer:
        views = renderer.render(names)
    tagged: set[str] = set()
    for view in views.values():
        for tag in view.tags:
            left, top, right, bottom = tag.box
            assert 0 <= left < right <= IMAGE_SIZE and 0 <= top < bottom <= IMAGE_SIZE, tag
            assert 0 <= tag.anchor[0] < IMAGE_SIZE and 0 <= tag.anchor[1] < IMAGE_SIZE
            tagged.add(tag.name)
    assert tagged == set(names)  # cylinders and both handles included, nothing that does not exist
    assert {"bottom_drawer_handle", "top_drawer_handle"} <= tagged


def test_the_views_are_evenly_lit_none_washed_out() -> None:
    """The top view once had 40% of its pixels white, the light of the key, the fill and the headlight summed."""
    world = World(build_scenario(_side("put_in_prismatic", Embodiment.SUCTION, obst=2)))
    with world.views() as renderer:
        views = renderer.render([n for n in world.object_names if n != "floor"])
    for view in views.values():
        washed = (view.rgb.min(axis=2) > 245).mean()
        assert washed < 0.1, f"{view.view}: {washed:.0%} of the pixels are white"


def test_suction_recording_uses_vacuum_calls_only() -> None:
    demo = record_demonstration(_side("sweep", Embodiment.SUCTION))
    assert demo.result.success, demo.result
    calls = {k.action.split("(")[0] for k in demo.keyframes[1:]}
    assert {"activate_vacuum", "deactivate_vacuum"} <= calls
    assert not calls & {"open_gripper", "close_gripper", "grasp_handle", "release_handle"}
    assert Atom("VacuumSuction") in demo.keyframes[0].state
    assert demo.views == () and all(not k.images for k in demo.keyframes)


def test_failed_expert_is_recorded_as_failed(tmp_path: Path) -> None:
    def stumbling_expert(api, tasks, rng) -> None:  # type: ignore[no-untyped-def]
        api.move_gripper_to(tasks[0].goal_objects[0], depth=0.015)
        raise MotionError("the cube slipped (test)")

    demo = record_demonstration(_side("pick_place", Embodiment.GRIPPER), expert=stumbling_expert)
    assert not demo.result.success
    assert demo.result.error == "MotionError: the cube slipped (test)"
    assert demo.result.subtask_results == (("pick_place", "fail"),)
    assert len(demo.keyframes) == 2
    save(demo, tmp_path / "failed")
    assert not load(tmp_path / "failed").result.success


def test_recording_is_reproducible() -> None:
    side = _side("put_in_prismatic", Embodiment.GRIPPER)
    first, second = record_demonstration(side), record_demonstration(side)
    assert first.actions == second.actions
    assert first.states == second.states


@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_objects_record_joint_values(embodiment: Embodiment) -> None:
    demo = record_demonstration(_side("put_in_hinge", embodiment, obst=1))
    assert demo.result.success, demo.result
    lid = [k.objects["hinge_lid"].joint for k in demo.keyframes]
    assert all(q is not None for q in lid)
    assert lid[0] < -0.7 and max(q for q in lid if q is not None) > 0.5  # opened, then closed again
