"""The sandbox next to a real simulator: the parent owns MuJoCo, the worker only asks it to act."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from nesycr.policy import Limits, PolicyStatus, run_policy
from tests.policy.policy_fake_api import child_processes

mujoco = pytest.importorskip("mujoco")

MODEL = """
<mujoco>
  <worldbody>
    <body name="tool" mocap="true" pos="0 0 1"><geom type="sphere" size="0.02" contype="0" conaffinity="0"/></body>
    <body name="cube" pos="0.4 0 0.55"><freejoint/><geom type="box" size="0.02 0.02 0.02"/></body>
    <geom type="plane" size="1 1 0.1" pos="0 0 0.5"/>
  </worldbody>
</mujoco>
"""


class MujocoApi:
    """Perception reads MjData; an action moves the mocap tool and steps the physics."""

    def __init__(self) -> None:
        self.model = mujoco.MjModel.from_xml_string(MODEL)
        self.data = mujoco.MjData(self.model)
        mujoco.mj_forward(self.model, self.data)

    def mapping(self) -> dict[str, Callable[..., object]]:
        return {"get_obj_pos": self.get_obj_pos, "move_to_position": self.move_to_position}

    def get_obj_pos(self, name: str) -> object:
        return self.data.body(name).xpos.copy()

    def move_to_position(self, pos: list[float]) -> None:
        self.data.mocap_pos[0] = pos
        for _ in range(50):
            mujoco.mj_step(self.model, self.data)


def test_policy_drives_a_simulator_it_cannot_touch() -> None:
    api = MujocoApi()
    source = """
p = get_obj_pos("cube")
move_to_position([p[0], p[1], p[2] + 0.1])
tool = get_obj_pos("tool")
print(round(tool[2] - p[2], 3))
"""
    outcome = run_policy(source, api.mapping(), Limits(cpu_seconds=5, wall_seconds=30, memory_mb=128))
    assert outcome.status is PolicyStatus.COMPLETED, outcome.message
    assert outcome.stdout.strip() == "0.1"
    assert api.data.time > 0  # the physics stepped in this process

    hostile = run_policy("while True:\n    move_to_position([0.4, 0.0, 0.9])", api.mapping(), Limits(
        cpu_seconds=5, wall_seconds=30, memory_mb=128, max_api_calls=20))  # fmt: skip
    assert hostile.status is PolicyStatus.KILLED
    steps_before = api.data.time
    api.move_to_position([0.3, 0.0, 0.8])
    assert api.data.time > steps_before  # the simulator still works after the sandbox stopped a program
    assert child_processes() == []
