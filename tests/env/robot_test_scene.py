"""A tiny scene for the robot, world and API tests: table, cubes, a hinged lid and a drawer.

Built with the same `SceneObject` contract as `nesycr.env.mujoco.scene`, so the tests of the robot
do not depend on the benchmark's task layouts.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco

from nesycr.embodiment import Embodiment
from nesycr.env.interfaces import ObjectKind, SceneObject
from nesycr.env.mujoco.panda import add_panda, add_welds

CUBE_HALF = 0.015
LID_PIVOT = (0.5, 0.25, 0.54)
"""Lid hinge: along -y through this point; the lid extends +x from it."""
LID_LENGTH = 0.12
DRAWER_AT = (0.42, -0.3, 0.53)


@dataclass(frozen=True)
class TinyScene:
    spec: mujoco.MjSpec
    objects: tuple[SceneObject, ...]
    embodiment: Embodiment


def _box(
    body: mujoco.MjsBody, name: str, pos: tuple[float, ...], half: tuple[float, ...], rgba: tuple[float, ...]
) -> str:
    geom = body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=list(pos), size=list(half))
    geom.rgba = list(rgba)
    return name


def _cube(spec: mujoco.MjSpec, name: str, pos: tuple[float, float, float]) -> SceneObject:
    body = spec.worldbody.add_body(name=name, pos=list(pos))
    body.add_freejoint(name=f"{name}_free")
    geom = _box(body, f"{name}_geom", (0.0, 0.0, 0.0), (CUBE_HALF,) * 3, (0.8, 0.1, 0.1, 1.0))
    return SceneObject(name, ObjectKind.CUBE, name, (geom,))


def build_tiny_scene(
    embodiment: Embodiment, *, cube_xy: tuple[float, float] = (0.45, 0.0), stacked: bool = False
) -> TinyScene:
    """Table, `red_cube` (and `blue_cube` on it when `stacked`), a hinged lid and a drawer."""
    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    floor = spec.worldbody.add_body(name="floor", pos=[0.5, 0.0, 0.25])
    objects = [SceneObject("floor", ObjectKind.FLOOR, "floor", (_box(floor, "floor_geom", (0, 0, 0), (0.5, 1.0, 0.25),
                                                                        (0.6, 0.5, 0.4, 1.0)),))]
    pedestal = spec.worldbody.add_body(name="pedestal", pos=[-0.05, 0.0, 0.25])
    _box(pedestal, "pedestal_geom", (0, 0, 0), (0.15, 0.2, 0.25), (0.3, 0.3, 0.3, 1.0))
    objects.append(_cube(spec, "red_cube", (*cube_xy, 0.5 + CUBE_HALF + 0.001)))
    if stacked:
        objects.append(_cube(spec, "blue_cube", (*cube_xy, 0.5 + 3 * CUBE_HALF + 0.003)))

    hinge_body = spec.worldbody.add_body(name="hinge_body", pos=[LID_PIVOT[0] + LID_LENGTH / 2, LID_PIVOT[1], 0.5])
    base = _box(hinge_body, "hinge_body_geom", (0.0, 0.0, 0.015), (0.06, 0.06, 0.015), (0.5, 0.3, 0.2, 1.0))
    lid = spec.worldbody.add_body(name="hinge_lid", pos=list(LID_PIVOT))
    lid_joint = lid.add_joint(name="hinge_lid_joint", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0.0, -1.0, 0.0])
    lid_joint.range = [0.0, 1.6]
    lid_joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    lid_joint.damping = [1.0, 0.0, 0.0]
    lid_geom = _box(lid, "hinge_lid_geom", (LID_LENGTH / 2, 0.0, 0.0), (LID_LENGTH / 2, 0.06, 0.004),
                    (0.6, 0.4, 0.3, 1.0))
    handle = lid.add_body(name="hinge_handle", pos=[LID_LENGTH - 0.015, 0.0, 0.012])
    handle_geom = _box(handle, "hinge_handle_geom", (0, 0, 0), (0.008, 0.03, 0.008), (0.2, 0.2, 0.2, 1.0))
    objects += [
        SceneObject("hinge_body", ObjectKind.HINGE_BODY, "hinge_body", (base,), group="hinge"),
        SceneObject("hinge_lid", ObjectKind.HINGE_LID, "hinge_lid", (lid_geom,), joint="hinge_lid_joint",
                    group="hinge"),
        SceneObject("hinge_handle", ObjectKind.HINGE_HANDLE, "hinge_handle", (handle_geom,),
                    joint="hinge_lid_joint", group="hinge"),
    ]

    cabinet = spec.worldbody.add_body(name="drawer_body", pos=[DRAWER_AT[0], DRAWER_AT[1] + 0.11, 0.55])
    housing = _box(cabinet, "drawer_body_geom", (0, 0, 0), (0.06, 0.05, 0.05), (0.4, 0.4, 0.5, 1.0))
    drawer = spec.worldbody.add_body(name="bottom_drawer", pos=list(DRAWER_AT))
    slide = drawer.add_joint(name="bottom_drawer_joint", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0.0, -1.0, 0.0])
    slide.range = [0.0, 0.123]
    slide.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    slide.damping = [10.0, 0.0, 0.0]
    tray = _box(drawer, "bottom_drawer_geom", (0, 0, 0), (0.05, 0.05, 0.015), (0.5, 0.5, 0.6, 1.0))
    knob = drawer.add_body(name="bottom_drawer_handle", pos=[0.0, -0.06, 0.0])
    knob_geom = _box(knob, "bottom_drawer_handle_geom", (0, 0, 0), (0.03, 0.008, 0.008), (0.2, 0.2, 0.2, 1.0))
    objects += [
        SceneObject("drawer_body", ObjectKind.DRAWER_BODY, "drawer_body", (housing,), group="cabinet"),
        SceneObject("bottom_drawer", ObjectKind.DRAWER, "bottom_drawer", (tray,), joint="bottom_drawer_joint",
                    group="cabinet"),
        SceneObject("bottom_drawer_handle", ObjectKind.DRAWER_HANDLE, "bottom_drawer_handle", (knob_geom,),
                    joint="bottom_drawer_joint", group="cabinet"),
    ]
    handles = add_panda(spec, embodiment)
    add_welds(spec, handles.tool_body, [o.body for o in objects if o.kind.movable])
    return TinyScene(spec, tuple(objects), embodiment)
