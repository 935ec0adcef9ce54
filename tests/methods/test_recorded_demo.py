"""NeSyCR on demonstrations recorded by the scripted expert in the MuJoCo scene (observer states)."""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")

from nesycr.embodiment import Embodiment
from nesycr.env.config import ScenarioSide, Side, SubtaskConfig
from nesycr.env.demonstration import record_demonstration
from nesycr.methods.nesycr import NeSyCR
from nesycr.methods.problem import TransferProblem
from nesycr.symbolic.atoms import Atom
from nesycr.symbolic.execution import Typing, rollout


def side(task: str, obst: int, embodiment: Embodiment, role: Side) -> ScenarioSide:
    config = SubtaskConfig(task=task, variant=0, obst_level=obst, multi_level=0)
    return ScenarioSide(0, role, 0, (config,), embodiment, True)


def transfer(task: str, source_obst: int, target_obst: int, target: Embodiment) -> TransferProblem:
    demo = record_demonstration(side(task, source_obst, Embodiment.GRIPPER, Side.SOURCE))
    if not demo.result.success:
        pytest.skip(f"the expert fails {task} obst {source_obst}: {demo.result.error}")
    scene = record_demonstration(side(task, target_obst, target, Side.TARGET), expert=lambda *_: None)
    return TransferProblem(
        demo.instruction, demo.states, demo.objects, scene.states[0], scene.objects, target, budget=10
    )


@pytest.mark.parametrize(
    ("task", "target_obst", "target", "needed"),
    [
        ("pick_place", 1, Embodiment.GRIPPER, None),
        ("put_in_prismatic", 2, Embodiment.GRIPPER, Atom("Closed", ("top_drawer",))),
        ("put_in_hinge", 1, Embodiment.SUCTION, Atom("Open", ("hinge_lid",))),
    ],
)
def test_recorded_demonstration_adapts_to_the_target(
    task: str, target_obst: int, target: Embodiment, needed: Atom | None
) -> None:
    p = transfer(task, 0, target_obst, target)
    spec = NeSyCR().specify(p)
    assert spec.converged, [s.verdict for s in spec.trace]
    check = rollout(p.target_state, spec.procedure, spec.goal, Typing(objects=frozenset(p.target_objects)))
    assert check.success and spec.goal
    if needed is not None:
        assert any(needed in op.add for op in spec.procedure)
