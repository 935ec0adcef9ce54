"""The running world: a compiled scene, its physics state and the robot's attachments.

`World` implements `RobotWorld` (and so `WorldView`) for the observer, the success checks,
the primitive API and the expert. It owns stepping, so the per-step handle drag and the every-30-steps check hooks
run whatever moves the simulation.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import mujoco
import numpy as np

from nesycr.embodiment import Embodiment
from nesycr.env.film import FILM_FPS, Take, frame_interval
from nesycr.env.geometry import segment_hits_box
from nesycr.env.interfaces import MotionTiming, ObjectKind, SceneObject, Segment
from nesycr.env.mujoco import motion
from nesycr.env.mujoco.bodies import FURNITURE_CONTYPE, GeomBox, set_furniture_contacts, weld_frame
from nesycr.env.mujoco.panda import FINGER_RANGE, RobotHandles, robot_handles, weld_name
from nesycr.env.mujoco.render import Renderer, WorldViews
from nesycr.env.robot.kinematics import HOME, PandaChain
from nesycr.env.rules import CHECK_INTERVAL
from nesycr.errors import EnvError, MotionError, UnknownObjectError

SETTLE_STEPS = 100
HANDLE_LEASH = 0.1
"""A grasped handle is let go when the tool point is farther than this from its box centre (m)."""
HINGE_TORQUE = 1.0
DRAWER_FORCE = 8.0
RELEASE_GAP = 0.002
RELEASE_CHECK = 10
"""A let-go object gets its robot contacts back once every tool geom is RELEASE_GAP (m) away,
checked every RELEASE_CHECK steps."""
JUST_WOKEN = -(1 + mujoco.mjMINAWAKE)
"""MuJoCo's `tree_asleep` value for a tree just woken: it counts up to -1 while the tree stays
still, and then the tree may sleep (skipped by the solver until something touches it)."""
HELD_CONAFFINITY = 1 | FURNITURE_CONTYPE
"""A welded object keeps touching the table, free objects and furniture but not the robot
(contype 0): the weld alone holds it. Left on, the pads or the cup pushing into the piece
fight the weld, and a light chess piece hangs tilted by up to 30 degrees."""


class SceneLike(Protocol):
    """What the world needs from `scene.build_scene`'s result."""

    @property
    def spec(self) -> mujoco.MjSpec: ...

    @property
    def objects(self) -> tuple[SceneObject, ...]: ...

    @property
    def embodiment(self) -> Embodiment: ...


@dataclass(frozen=True)
class WorldEvent:
    """Something the world did on its own (a handle slipping out of reach), for the record."""

    step: int
    text: str


def did_you_mean(name: str, names: Sequence[str]) -> str:
    close = difflib.get_close_matches(name, names, n=3)
    return f"; did you mean {', '.join(repr(c) for c in close)}?" if close else f"; known objects: {list(names)}"


def _let_rest_sleep(scene: SceneLike, arm_root: str) -> None:
    """Switch on MuJoCo's sleeping islands: a tree still for a few steps is skipped until touched.

    Most objects of a scene rest while the arm works on one, and their contacts were most of a
    step's cost. Three never sleep. The arm: a sleeping tree ignores its actuators, so it
    would not follow its next target. And two that MuJoCo's rest test (speed under a
    tolerance for a few steps) cannot tell from rest: a lid, whose damped hinge speeds up
    from rest under its weight so slowly that it would freeze part way (an open lid 0.015 rad
    short of its stop); and a fruit, which can balance on another fruit or a rim, an unstable
    rest it leaves only by a slow roll (an orange was frozen on top of an apple, and the lid
    then closed on it). A drawer's weight does not move it along its slide, so it may sleep.
    """
    spec = scene.spec
    spec.option.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    never = [arm_root]
    never += [obj.body for obj in scene.objects if obj.kind in (ObjectKind.HINGE_LID, ObjectKind.FRUIT)]
    for body in never:
        spec.body(body).sleep = mujoco.mjtSleepPolicy.mjSLEEP_NEVER


class World:
    """A compiled scene stepping under MuJoCo, with the robot at home and every object settled."""

    def __init__(self, scene: SceneLike, *, timestep: float = 0.004, settle_steps: int = SETTLE_STEPS) -> None:
        self._scene = scene
        self._embodiment = Embodiment.parse(scene.embodiment)
        self.robot: RobotHandles = robot_handles(self._embodiment)
        self.chain = PandaChain(self._embodiment, base_pos=tuple(scene.spec.body(self.robot.base_body).pos))
        _let_rest_sleep(scene, self.robot.link_bodies[0])
        self.model = scene.spec.compile()
        self.model.opt.timestep = timestep
        self.model.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        set_furniture_contacts(self.model, scene.objects)
        self.data = mujoco.MjData(self.model)
        self._objects = {obj.name: obj for obj in scene.objects}
        self._names = tuple(obj.name for obj in scene.objects)
        self._geoms = {obj.name: np.array([self.model.geom(g).id for g in obj.geoms], dtype=int)
                       for obj in scene.objects}
        self._boxes = {name: GeomBox(self.model, geoms) for name, geoms in self._geoms.items()}
        self._arm_qpos = np.array([self.model.joint(j).qposadr[0] for j in self.robot.arm_joints])
        self._arm_dof = np.array([self.model.joint(j).dofadr[0] for j in self.robot.arm_joints])
        self._arm_act = np.array([self.model.actuator(a).id for a in self.robot.arm_actuators])
        # kv / kp of each arm actuator (force = kp * ctrl - kp * q - kv * qdot), read off the model.
        self._arm_lead = -self.model.actuator_biasprm[self._arm_act, 2] / self.model.actuator_gainprm[self._arm_act, 0]
        self._finger_qpos = np.array([self.model.joint(j).qposadr[0] for j in self.robot.finger_joints], dtype=int)
        self._finger_act = np.array([self.model.actuator(a).id for a in self.robot.finger_actuators], dtype=int)
        self._tool_site = self.model.site(self.robot.tool_site).id
        self._tool_body = self.model.body(self.robot.tool_body).id
        self._link7 = self.model.body(self.robot.link7_body).id
        self._arm_tree = int(self.model.body_treeid[self.model.body(self.robot.link_bodies[0]).id])
        self._tool_bodies = {self.model.body(b).id for b in self.robot.bodies[len(self.robot.link_bodies) + 1 :]}
        self._pads = [self.model.geom(g).id for g in self.robot.finger_pad_geoms]
        self._check_hooks: list[Callable[[World], None]] = []
        self._takes: list[Take] = []
        self._step = 0
        self._closed = False
        self._welded: str | None = None
        self._held_classes = (np.zeros(0, dtype=int), np.zeros(0, dtype=int))
        self._released: str | None = None
        self._tool_geoms = [g for g in range(self.model.ngeom) if self.model.geom_bodyid[g] in self._tool_bodies]
        self._handle: str | None = None
        self.events: list[WorldEvent] = []
        self._box_bodies = {name: tuple(int(b) for b in np.unique(self.model.geom_bodyid[geoms]))
                            for name, geoms in self._geoms.items()}
        self._box_cache: dict[str, tuple[bytes, np.ndarray]] = {}
        self.data.qpos[self._arm_qpos] = HOME
        self._arm_goal = np.array(HOME, dtype=float)
        self.data.ctrl[self._arm_act] = HOME
        self.data.qpos[self._finger_qpos] = FINGER_RANGE[1]
        self.data.ctrl[self._finger_act] = FINGER_RANGE[1]
        mujoco.mj_forward(self.model, self.data)
        self.step(settle_steps)

    # --- WorldView -------------------------------------------------------------------------

    @property
    def embodiment(self) -> Embodiment:
        return self._embodiment

    @property
    def object_names(self) -> tuple[str, ...]:
        return self._names

    def scene_object(self, name: str) -> SceneObject:
        try:
            return self._objects[name]
        except KeyError:
            raise UnknownObjectError(f"{name!r} is not an object of this scene{did_you_mean(name, self._names)}") \
                from None

    def aabb(self, name: str) -> np.ndarray:
        """The object's world box, computed again only when one of its bodies has moved.

        A box is a function of its bodies' poses alone, and most objects rest (or sleep) while
        the success checks ask for their boxes every 30 steps.
        """
        self.scene_object(name)
        pose = b"".join(self.data.xpos[b].tobytes() + self.data.xquat[b].tobytes() for b in self._box_bodies[name])
        cached = self._box_cache.get(name)
        if cached is None or cached[0] != pose:
            cached = (pose, self._boxes[name](self.data))
            self._box_cache[name] = cached
        return cached[1].copy()

    def linear_speed(self, name: str) -> float:
        body = self.model.body(self.scene_object(name).body).id
        vel = np.empty(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, body, vel, 0)
        return float(np.linalg.norm(vel[3:]))

    def joint_position(self, name: str) -> float:
        joint = self._joint_of(name)
        return float(self.data.qpos[self.model.jnt_qposadr[joint]])

    def joint_range(self, name: str) -> tuple[float, float]:
        low, high = self.model.jnt_range[self._joint_of(name)]
        return float(low), float(high)

    def joint_frame(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """The world point and unit direction of the object's joint axis (a hinge's line, a slide's travel)."""
        joint = self._joint_of(name)
        return self.data.xanchor[joint].copy(), self.data.xaxis[joint].copy()

    def touching_tool(self, name: str) -> bool:
        """Is any geom of the object in contact with a robot geom of the hand, fingers or cup?"""
        geoms = set(self._geoms[self.scene_object(name).name].tolist())
        tool_bodies = self._tool_bodies
        contacts = self.data.contact[: self.data.ncon]
        for g1, g2 in zip(contacts.geom1, contacts.geom2, strict=True):
            if (g1 in geoms and self.model.geom_bodyid[g2] in tool_bodies) or (
                g2 in geoms and self.model.geom_bodyid[g1] in tool_bodies
            ):
                return True
        return False

    def in_hand(self, name: str) -> bool:
        box = self.aabb(name)
        if self._embodiment is Embodiment.GRIPPER:
            start, end = (self.data.geom_xpos[g] for g in self._pads)
            return segment_hits_box(start, end, box)
        tool = self.data.site_xpos[self._tool_site]
        probe = tool + 0.05 * (tool - self.data.xpos[self._link7])
        return bool(np.all(probe >= box[0]) and np.all(probe <= box[1]))

    @property
    def gripper_closed(self) -> bool:
        return self._closed

    @property
    def held(self) -> str | None:
        return self._welded or self._handle

    @property
    def welded(self) -> str | None:
        return self._welded

    @property
    def grasped_handle(self) -> str | None:
        return self._handle

    @property
    def step_count(self) -> int:
        return self._step

    # --- reading the robot -----------------------------------------------------------------

    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def arm_q(self) -> np.ndarray:
        q: np.ndarray = self.data.qpos[self._arm_qpos].copy()
        return q

    @property
    def arm_target(self) -> np.ndarray:
        """Where the joints are headed (the control may lead it, see `set_arm_target`)."""
        return self._arm_goal.copy()

    def tool_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """World position and rotation of the tool point, as MuJoCo last computed them."""
        return self.data.site_xpos[self._tool_site].copy(), self.data.site_xmat[self._tool_site].reshape(3, 3).copy()

    def body_yaw(self, name: str) -> float:
        """Yaw of the object's body from its quaternion (rotation about world z)."""
        w, x, y, z = self.data.xquat[self.model.body(self.scene_object(name).body).id]
        return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))

    @property
    def timestep(self) -> float:
        return float(self.model.opt.timestep)

    def views(self) -> WorldViews:
        """A renderer of the three views bound to this world's state."""
        return WorldViews(Renderer(self.model), self.data, {name: ids.tolist() for name, ids in self._geoms.items()})

    # --- acting ----------------------------------------------------------------------------

    def plan_path(self, poses: Sequence[tuple[np.ndarray, np.ndarray]], timing: MotionTiming) -> list[Segment]:
        return motion.plan_path(self, poses, timing)

    def execute(self, segments: Sequence[Segment], timing: MotionTiming) -> None:
        motion.execute(self, segments, timing)

    def add_check_hook(self, hook: Callable[[World], None]) -> None:
        """Call `hook(world)` every 30 steps from now on (the success checks attach here)."""
        self._check_hooks.append(hook)

    def film(self, fps: float = FILM_FPS) -> Take:
        """Keep the joint positions every 1/fps simulated seconds from now on, starting with the state now."""
        take = Take(frame_interval(self.timestep, fps), self.timestep, lambda: self.data.qpos)
        take.frame()
        self._takes.append(take)
        return take

    def set_arm_target(self, q: Sequence[float], velocity: Sequence[float] | None = None) -> None:
        """Joint targets, and the speed they move at when they follow a trajectory.

        A position actuator pushes with kp * (ctrl - q) - kv * qdot, so a joint following a
        moving target lags kv / kp * speed behind it; on the wrist (12 Nm limit) the damping
        alone saturates at 0.06 rad/s. Leading the control by kv / kp * velocity makes the
        force kp * (q_target - q) + kv * (velocity - qdot): the trajectory's own speed.
        """
        self._arm_goal = np.asarray(q, dtype=float).copy()
        ctrl = self._arm_goal
        if velocity is not None:
            ctrl = ctrl + self._arm_lead * np.asarray(velocity, dtype=float)
        self.data.ctrl[self._arm_act] = ctrl

    def set_gripper_closed(self, closed: bool) -> None:
        """The software flag (also the vacuum's), and the finger targets on the gripper."""
        self._closed = closed
        if self._finger_act.size:
            self.data.ctrl[self._finger_act] = FINGER_RANGE[0] if closed else FINGER_RANGE[1]

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self._drag_handle()
            mujoco.mj_step(self.model, self.data)
            self._keep_the_arms_island_awake()
            self._step += 1
            if self._released is not None and self._step % RELEASE_CHECK == 0:
                self._restore_contacts()
            if self._step % CHECK_INTERVAL == 0:
                for hook in self._check_hooks:
                    hook(self)
            for take in self._takes:
                if self._step % take.every == 0:
                    take.frame()

    def attach(self, name: str) -> None:
        """Weld a movable object to the tool at its current relative pose."""
        obj = self.scene_object(name)
        if self._welded is not None:
            raise MotionError(f"cannot attach {name!r}: {self._welded!r} is already attached; release it first")
        if not obj.kind.movable:
            raise MotionError(f"cannot attach {name!r}: a {obj.kind.value} is fixed to the scene, not a free object")
        eq = self._weld_id(obj)
        anchor, rel_quat = weld_frame(self.data, self._tool_body, self.model.body(obj.body).id)
        self.model.eq_data[eq, :] = 0.0
        self.model.eq_data[eq, 0:3] = anchor
        self.model.eq_data[eq, 6:10] = rel_quat
        self.model.eq_data[eq, 10] = 1.0
        self.data.eq_active[eq] = 1
        self._welded = name
        geoms = self._geoms[name]
        if self._released == name:
            self._released = None  # taken again before it came clear: its classes are still saved
        else:
            if self._released is not None:
                self._give_back_contacts()
            self._held_classes = (self.model.geom_contype[geoms].copy(), self.model.geom_conaffinity[geoms].copy())
        self.model.geom_contype[geoms] = 0
        self.model.geom_conaffinity[geoms] = HELD_CONAFFINITY
        if self._finger_act.size:
            # The fingers stop where they met the object instead of closing through it.
            self.data.ctrl[self._finger_act] = self.data.qpos[self._finger_qpos]

    def detach(self) -> None:
        """Drop the welded object, if any."""
        if self._welded is not None:
            self.data.eq_active[self._weld_id(self.scene_object(self._welded))] = 0
            self._released = self._welded
            self._welded = None
            self._restore_contacts()

    def tool_to_handle(self, name: str) -> float:
        box = self.aabb(name)
        return float(np.linalg.norm(self.data.site_xpos[self._tool_site] - box.mean(axis=0)))

    def grasp_handle(self, name: str) -> None:
        obj = self.scene_object(name)
        if not obj.kind.is_handle or obj.joint is None:
            raise MotionError(f"{name!r} is a {obj.kind.value}, not a handle on a joint; grasp a *_handle object")
        if self._welded is not None:
            raise MotionError(f"cannot grasp {name!r} while holding {self._welded!r}; release it first")
        distance = self.tool_to_handle(name)
        if distance > HANDLE_LEASH:
            raise MotionError(
                f"handle {name!r} is {distance:.3f} m from the tool point (at most {HANDLE_LEASH} m); "
                f"move the gripper to the handle first"
            )
        self._handle = name

    def release_handle(self) -> None:
        """Stop dragging the handle (the fingers stay as they are)."""
        self._handle = None
        self.data.qfrc_applied[:] = 0.0

    # --- internals -------------------------------------------------------------------------

    def _restore_contacts(self) -> None:
        """Give a let-go object back its contacts with the robot once it is clear of the tool.

        While welded it may sit a few millimetres into the pads or the cup (the grasp pressed
        it); switched back on there, the contacts would kick it as it is set down.
        """
        assert self._released is not None
        for g in self._geoms[self._released]:
            for t in self._tool_geoms:
                if mujoco.mj_geomDistance(self.model, self.data, int(g), t, RELEASE_GAP, None) < RELEASE_GAP:
                    return
        self._give_back_contacts()

    def _give_back_contacts(self) -> None:
        """The let-go object's saved contact classes, now, whether or not it is clear of the tool."""
        assert self._released is not None
        geoms = self._geoms[self._released]
        self.model.geom_contype[geoms], self.model.geom_conaffinity[geoms] = self._held_classes
        self._released = None

    def _keep_the_arms_island_awake(self) -> None:
        """Whatever the arm touches or holds may sleep only MuJoCo's minimum after it is let go.

        MuJoCo counts each tree's still steps on its own, and sleeps a tree once it is out of
        any island that cannot sleep. A cube the arm held still would count down inside the
        arm's island and, let go, be put to sleep at once, in mid-air. Restarting the count
        of every tree in the arm's island at each step keeps it awake until it has fallen or
        come to rest on its own. (Trees in an island are awake, so no sleeping tree's entry, a
        link of its island's cycle, is written.)
        """
        islands = self.data.tree_island
        island = islands[self._arm_tree]
        if island >= 0:
            self.data.tree_asleep[islands == island] = JUST_WOKEN

    def _joint_of(self, name: str) -> int:
        obj = self.scene_object(name)
        if obj.joint is None:
            raise EnvError(f"{name!r} ({obj.kind.value}) has no joint; only lids, drawers and their handles do")
        return int(self.model.joint(obj.joint).id)

    def _weld_id(self, obj: SceneObject) -> int:
        try:
            return int(self.model.equality(weld_name(obj.body)).id)
        except KeyError:
            raise EnvError(
                f"no weld for body {obj.body!r} of {obj.name!r}: the scene must call add_welds for every movable body"
            ) from None

    def _drag_handle(self) -> None:
        """Pull the grasped handle's joint toward the tool; let go beyond the leash."""
        if self._handle is None:
            return
        obj = self.scene_object(self._handle)
        assert obj.joint is not None
        joint = self.model.joint(obj.joint).id
        dof = self.model.jnt_dofadr[joint]
        handle = self.aabb(self._handle).mean(axis=0)
        tool = self.data.site_xpos[self._tool_site]
        offset = tool - handle
        distance = float(np.linalg.norm(offset))
        if distance > HANDLE_LEASH:
            self.events.append(WorldEvent(self._step, f"released {self._handle} (tool {distance:.3f} m away)"))
            self.release_handle()
            return
        axis = self.data.xaxis[joint]
        if self.model.jnt_type[joint] == mujoco.mjtJoint.mjJNT_HINGE:
            turn = float(np.dot(axis, np.cross(handle - self.data.xanchor[joint], offset)))
            self.data.qfrc_applied[dof] = math.copysign(HINGE_TORQUE, turn) if abs(turn) > 1e-9 else 0.0
        else:
            unit = offset / distance if distance > 1e-9 else np.zeros(3)
            self.data.qfrc_applied[dof] = DRAWER_FORCE * float(np.dot(axis, unit))
