"""Seeds are scenarios: seed 0 is the reference layout, others vary within the stated tolerances."""

from __future__ import annotations

import math

import numpy as np

from nesycr.embodiment import Embodiment
from nesycr.env.config import SubtaskConfig
from nesycr.env.layout import lay_out
from nesycr.env.mujoco.scene import build_scene
from nesycr.env.tasks import build_tasks
from nesycr.env.variation import FRICTION_SCALE, MASS_SCALE, OBJECT_SHIFT, OBJECT_TURN, TASK_SHIFT, describe

SUBTASKS = (
    SubtaskConfig(task="pick_place", variant=2, obst_level=2, multi_level=2),
    SubtaskConfig(task="put_in_hinge", variant=1, obst_level=2, multi_level=2),
    SubtaskConfig(task="sweep", variant=0, obst_level=1, multi_level=2),
    SubtaskConfig(task="put_in_prismatic", variant=3, obst_level=0, multi_level=2),
)


def _poses(seed: int) -> dict[str, tuple[tuple[float, float, float], float, bool]]:
    layout = lay_out(SUBTASKS, 5, Embodiment.GRIPPER, seed)
    return {p.root.name: (p.pos, p.yaw, p.free) for t in layout.tasks for p in t.placed}


def test_seed_zero_is_the_reference_layout_exactly() -> None:
    reference = {p.root.name: (p.pos, p.yaw, p.free) for t in build_tasks(SUBTASKS, 5) for p in t.placed}
    assert _poses(0) == reference
    assert lay_out(SUBTASKS, 5, Embodiment.GRIPPER, 0).physics.mass == {}


def test_other_seeds_move_every_object_within_the_tolerances_and_rerun_bit_for_bit() -> None:
    zero, one = _poses(0), _poses(1)
    assert one == _poses(1)
    assert one != _poses(2)
    moved = 0
    for name, (pos, yaw, free) in zero.items():
        shift = np.abs(np.subtract(one[name][0], pos))
        limit = TASK_SHIFT + (OBJECT_SHIFT if free else 0.0)
        assert np.all(shift[:2] <= limit + 1e-12) and shift[2] == 0.0, (name, shift)
        assert abs(one[name][1] - yaw) <= (OBJECT_TURN if free else 0.0) + 1e-12
        moved += bool(np.any(shift > 0))
    assert moved == len(zero)
    physics = lay_out(SUBTASKS, 5, Embodiment.SUCTION, 1).physics
    assert physics.mass and all(MASS_SCALE[0] <= f <= MASS_SCALE[1] for f in physics.mass.values())
    assert all(FRICTION_SCALE[0] <= f <= FRICTION_SCALE[1] for f in physics.friction.values())
    assert physics == lay_out(SUBTASKS, 5, Embodiment.GRIPPER, 1).physics


def test_a_stack_moves_as_one_and_both_sides_vary_alike() -> None:
    layout = lay_out(SUBTASKS, 5, Embodiment.GRIPPER, 3)
    stack = layout.tasks[0].stack  # type: ignore[attr-defined]
    pos = {p.root.name: p.pos for p in layout.tasks[0].placed}
    assert len({(round(pos[c][0], 12), round(pos[c][1], 12)) for c in stack}) == 1
    other = lay_out(SUBTASKS, 5, Embodiment.SUCTION, 3)
    assert [p.pos for t in other.tasks for p in t.placed] == [p.pos for t in layout.tasks for p in t.placed]


def test_the_physics_factors_reach_the_model() -> None:
    plain = build_scene(SUBTASKS[:1], 5, Embodiment.GRIPPER, seed=0, with_robot=False).spec.compile()
    varied_scene = build_scene(SUBTASKS[:1], 5, Embodiment.GRIPPER, seed=1, with_robot=False)
    varied = varied_scene.spec.compile()
    cube = next(o for o in varied_scene.objects if o.name.endswith("_cube"))
    ratio = varied.body(cube.body).mass[0] / plain.body(cube.body).mass[0]
    assert MASS_SCALE[0] <= ratio <= MASS_SCALE[1] and not math.isclose(ratio, 1.0)
    friction = varied.geom(cube.geoms[0]).friction[0]
    assert FRICTION_SCALE[0] <= friction <= FRICTION_SCALE[1] and not math.isclose(friction, 1.0)
    assert "seed 0 is the reference layout" in describe()
