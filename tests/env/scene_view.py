"""A robot-free WorldView over a compiled scene, for layout and observer tests.

The real `World` adds the robot; these tests check what the scene itself does (objects
settle, joints start where the task put them) without depending on it.
"""

from __future__ import annotations

import mujoco
import numpy as np

from nesycr.embodiment import Embodiment
from nesycr.env.interfaces import SceneObject
from nesycr.env.mujoco.bodies import GeomBox
from nesycr.env.mujoco.scene import Scene


class SceneView:
    def __init__(self, scene: Scene, settle_steps: int = 0) -> None:
        self.model = scene.spec.compile()
        self.data = mujoco.MjData(self.model)
        self._objects = {o.name: o for o in scene.objects}
        self._geoms = {o.name: [self.model.geom(g).id for g in o.geoms] for o in scene.objects}
        self._embodiment = scene.embodiment
        self._steps = 0
        mujoco.mj_forward(self.model, self.data)
        self.step(settle_steps)

    def step(self, n: int) -> None:
        for _ in range(n):
            mujoco.mj_step(self.model, self.data)
        self._steps += n
        mujoco.mj_forward(self.model, self.data)

    @property
    def embodiment(self) -> Embodiment:
        return self._embodiment

    @property
    def object_names(self) -> tuple[str, ...]:
        return tuple(self._objects)

    def scene_object(self, name: str) -> SceneObject:
        return self._objects[name]

    def aabb(self, name: str) -> np.ndarray:
        return GeomBox(self.model, np.asarray(self._geoms[name]))(self.data)

    def linear_speed(self, name: str) -> float:
        vel = np.empty(6)
        body = self.model.body(self._objects[name].body).id
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, body, vel, 0)
        return float(np.linalg.norm(vel[3:]))

    def _joint(self, name: str) -> mujoco._structs._MjModelJointViews:
        joint = self._objects[name].joint
        assert joint is not None, f"{name} has no joint"
        return self.model.joint(joint)

    def joint_position(self, name: str) -> float:
        return float(self.data.qpos[self._joint(name).qposadr[0]])

    def joint_range(self, name: str) -> tuple[float, float]:
        lo, hi = self._joint(name).range
        return float(lo), float(hi)

    def set_joint(self, name: str, value: float) -> None:
        self.data.qpos[self._joint(name).qposadr[0]] = value
        mujoco.mj_forward(self.model, self.data)

    def teleport(self, name: str, pos: tuple[float, float, float]) -> None:
        """Put a free object at `pos` (body origin), at rest."""
        joint = self.model.joint(f"{name}/free")
        self.data.qpos[joint.qposadr[0] : joint.qposadr[0] + 3] = pos
        self.data.qvel[joint.dofadr[0] : joint.dofadr[0] + 6] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def push(self, name: str, force: tuple[float, float, float], steps: int) -> None:
        """Apply a world-frame force at the body's centre of mass for `steps` steps."""
        body = self.model.body(self._objects[name].body).id
        self.data.xfrc_applied[body, :3] = force
        self.step(steps)
        self.data.xfrc_applied[body, :3] = 0.0

    def slide(self, name: str, velocity: tuple[float, float], steps: int) -> None:
        """Drive a free object's horizontal velocity for `steps` steps, like a pusher would."""
        dof = self.model.joint(f"{name}/free").dofadr[0]
        for _ in range(steps):
            self.data.qvel[dof : dof + 2] = velocity
            mujoco.mj_step(self.model, self.data)
        self._steps += steps
        mujoco.mj_forward(self.model, self.data)

    def in_hand(self, name: str) -> bool:
        return False

    @property
    def gripper_closed(self) -> bool:
        return False

    @property
    def held(self) -> str | None:
        return None

    @property
    def welded(self) -> str | None:
        return None

    @property
    def grasped_handle(self) -> str | None:
        return None

    @property
    def step_count(self) -> int:
        return self._steps
