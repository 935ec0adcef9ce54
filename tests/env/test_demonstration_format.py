"""The on-disk demonstration format: save, load, round trip, and clear errors on bad folders."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.config import ScenarioSide, Side, SubtaskConfig
from nesycr.env.demonstration import (
    MANIFEST,
    Demonstration,
    ExpertResult,
    Keyframe,
    ObjectState,
    atom_from_text,
    load,
    save,
)
from nesycr.env.mujoco.render import encode_png
from nesycr.errors import DemonstrationError
from nesycr.symbolic.atoms import Atom


def _demo(tmp_path: Path, *, success: bool = True, images: bool = True) -> Demonstration:
    work = tmp_path / "work"
    work.mkdir()
    keyframes = []
    for index, (action, support) in enumerate(
        [("reset", "floor"), ("move_gripper_to('red_cube', depth=0.015)", "floor")]
    ):
        paths = {}
        if images:
            for view in ("top", "top_tagged", "front", "front_tagged", "back", "back_tagged"):
                path = work / f"{view}-{index}.png"
                path.write_bytes(encode_png(np.full((8, 8, 3), 40 * index, np.uint8)))
                paths[view] = path
        keyframes.append(
            Keyframe(
                index=index,
                action=action,
                sim_step=100 + 300 * index,
                objects={
                    "floor": ObjectState(pos=(0.5, 0.0, 0.5), bbox=((0.0, -1.0, 0.0), (1.0, 1.0, 0.5))),
                    "red_cube": ObjectState(
                        pos=(0.4, 0.1, 0.515), bbox=((0.385, 0.085, 0.5), (0.415, 0.115, 0.53))
                    ),
                    "hinge_lid": ObjectState(
                        pos=(0.6, 0.2, 0.6), bbox=((0.5, 0.1, 0.55), (0.7, 0.3, 0.65)), joint=0.785
                    ),
                },
                state=frozenset({Atom("OnTopOf", ("red_cube", support)), Atom("GripperOpen")}),
                images=paths,
            )
        )
    side = ScenarioSide(
        episode_id=3,
        side=Side.SOURCE,
        seed=0,
        subtasks=(SubtaskConfig(task="pick_place", variant=1, obst_level=1, multi_level=0),),
        embodiment=Embodiment.GRIPPER,
        embodiment_atom=True,
    )
    return Demonstration(
        instruction="Put the cubes in the box. ",
        objects=("floor", "red_cube", "hinge_lid"),
        keyframes=tuple(keyframes),
        result=ExpertResult(
            success=success,
            subtask_results=(("pick_place", "full_success" if success else "fail"),),
            goal_label=("red_cube",),
            goal_sequence=("red_cube",) if success else (),
            error=None if success else "MotionError: red_cube is out of reach",
            sim_steps=700,
            sim_seconds=1.4,
            wall_seconds=0.9,
        ),
        config=side,
        config_name="obst_low",
        views=("top", "front", "back") if images else (),
    )


def test_round_trip_keeps_everything(tmp_path: Path) -> None:
    demo = _demo(tmp_path)
    save(demo, tmp_path / "demo")
    assert sorted(p.name for p in (tmp_path / "demo" / "frames").iterdir()) == sorted(
        ["top", "top_tagged", "front", "front_tagged", "back", "back_tagged"]
    )
    loaded = load(tmp_path / "demo")
    assert loaded.instruction == demo.instruction and loaded.objects == demo.objects
    assert loaded.config == demo.config and loaded.config_name == "obst_low"
    assert loaded.result == demo.result
    assert loaded.embodiment is Embodiment.GRIPPER
    assert loaded.states == demo.states and loaded.actions == demo.actions
    for ours, theirs in zip(demo.keyframes, loaded.keyframes, strict=True):
        assert theirs.objects == ours.objects and theirs.sim_step == ours.sim_step
        assert (
            theirs.images["top_tagged"] == tmp_path / "demo" / "frames" / "top_tagged" / f"{ours.index}.png"
        )
        assert theirs.png("front", tagged=True) == ours.png("front", tagged=True)
    save(loaded, tmp_path / "demo")  # saving in place keeps the frames where they are
    assert load(tmp_path / "demo").keyframes[1].png("top") == demo.keyframes[1].png("top")


def test_failed_expert_run_stays_failed(tmp_path: Path) -> None:
    save(_demo(tmp_path, success=False, images=False), tmp_path / "demo")
    manifest = json.loads((tmp_path / "demo" / MANIFEST).read_text())
    assert manifest["expert"]["success"] is False and "MotionError" in manifest["expert"]["error"]
    loaded = load(tmp_path / "demo")
    assert not loaded.result.success and loaded.views == ()
    with pytest.raises(DemonstrationError, match="has no 'top' image"):
        loaded.keyframes[0].png("top")


def _corrupt(tmp_path: Path, change: object) -> Path:
    folder = tmp_path / "demo"
    save(_demo(tmp_path), folder)
    manifest = json.loads((folder / MANIFEST).read_text())
    change(manifest)  # type: ignore[operator]
    (folder / MANIFEST).write_text(json.dumps(manifest))
    return folder


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda m: m.update(format="something-else"), "format"),
        (lambda m: m["keyframes"][1].update(index=5), r"keyframes\[1\] has index 5"),
        (lambda m: m["keyframes"][0]["state"].append("OnTopOf red_cube"), "not an atom"),
        (lambda m: m["keyframes"][0]["objects"].update(ghost=m["keyframes"][0]["objects"]["floor"]), "ghost"),
        (lambda m: m["config"]["subtasks"][0].update(task="juggle"), r"config\.subtasks\.0\.task"),
        (lambda m: m["expert"].pop("success"), r"expert\.success"),
        (lambda m: m["keyframes"][0]["images"].update(top="frames/top/99.png"), "missing"),
    ],
)
def test_bad_manifest_is_a_clear_error(tmp_path: Path, change: object, message: str) -> None:
    folder = _corrupt(tmp_path, change)
    with pytest.raises(DemonstrationError, match=message):
        load(folder)


def test_missing_or_broken_manifest(tmp_path: Path) -> None:
    with pytest.raises(DemonstrationError, match=r"manifest\.json is missing"):
        load(tmp_path)
    (tmp_path / MANIFEST).write_text("{not json")
    with pytest.raises(DemonstrationError, match="not valid JSON at line 1"):
        load(tmp_path)


def test_atom_text() -> None:
    assert atom_from_text("(OnTopOf red_cube floor)") == Atom("OnTopOf", ("red_cube", "floor"))
    assert atom_from_text(" (GripperOpen) ") == Atom("GripperOpen")
    with pytest.raises(DemonstrationError):
        atom_from_text("(OnTopOf (red_cube) floor)")
