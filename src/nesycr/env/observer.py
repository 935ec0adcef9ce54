"""The privileged state observer: the symbolic state of the world, computed from geometry.

Every predicate of the paper's Figure 6, decided by the reference's rules and the shared
thresholds of `nesycr.env.rules` (so the observer and the success checks agree):

* end effector: (GripperOpen)/(GripperClosed) or (VacuumInactive)/(VacuumActive);
* holding, only while closed: the alphabetically first of the welded object and the grasped
  handle, as (GripperHolding x)/(VacuumAttached x);
* surrounding, only while open and nothing is held: the first (sorted) object passing the
  in-hand test, not the floor, a handle or a container body, as (GripperSurrounding x)/(VacuumAligned x);
* (Open x)/(Closed x) for the lid and drawers, by `rules.is_open` / `rules.is_closed`, with
  hysteresis: between the two thresholds a part keeps what the previous reading said (a lid
  that left Closed but never reached Open is still closed, not "neither"), and with no
  previous reading it is neither;
* (InsideOf a c): AABB inside the container's padded AABB, the smallest container wins; only
  a receptacle (box, tray, hinged body, drawer, cabinet, table) contains, and a jointed part is
  inside nothing, so a bishop that toppled against a knight is not "inside" it, nor a handle
  swung low over a fruit;
* (OnTopOf a s) for objects inside nothing, (OverOf w o) for a welded object that is
  neither inside nor on anything, o being what lies nearest below it (not the table under a
  box it is held just above); relations within one articulated assembly are not observed,
  and a jointed part (lid, drawer, handle) rests on nothing: its joint carries it, so a handle
  swung over a fruit is not "on top of" the fruit;
* (OnTopOf top_drawer bottom_drawer_handle) while the top drawer overhangs the bottom handle;
* the embodiment atom (FingerGripper)/(VacuumSuction) when asked for.
"""

from __future__ import annotations

import numpy as np

from nesycr.embodiment import Embodiment
from nesycr.env.geometry import inside, overlaps_xy, volume, xy_overlap
from nesycr.env.interfaces import ObjectKind, SceneObject, WorldView
from nesycr.env.rules import (
    ON_TOP_BELOW_TOLERANCE,
    ON_TOP_GAP,
    ON_TOP_MIN_OVERLAP,
    OVER_GAP,
    XY_TOLERANCE,
    inside_aabb,
    is_closed,
    is_open,
)
from nesycr.symbolic import Atom
from nesycr.symbolic.atoms import State

ARTICULATED = (ObjectKind.HINGE_LID, ObjectKind.DRAWER)
NOT_SURROUNDED = (
    ObjectKind.FLOOR,
    ObjectKind.HINGE_HANDLE,
    ObjectKind.DRAWER_HANDLE,
    ObjectKind.HINGE_BODY,
    ObjectKind.DRAWER_BODY,
)
RECEPTACLES = (
    ObjectKind.FLOOR,
    ObjectKind.TOY_BOX,
    ObjectKind.CHESS_BOX,
    ObjectKind.HINGE_BODY,
    ObjectKind.DRAWER,
    ObjectKind.DRAWER_BODY,
)
"""The kinds that hold things in them: the only second arguments of InsideOf."""
JOINTED = (ObjectKind.HINGE_LID, ObjectKind.DRAWER, ObjectKind.HINGE_HANDLE, ObjectKind.DRAWER_HANDLE)
"""Parts their joint carries: never the first argument of OnTopOf."""
_NO_PAD = (0.0, 0.0, 0.0)


def _same_group(a: SceneObject, b: SceneObject) -> bool:
    return a.group is not None and a.group == b.group


def _effector_atoms(world: WorldView) -> set[Atom]:
    """Status, holding and surrounding atoms."""
    vacuum = world.embodiment is Embodiment.SUCTION
    closed = world.gripper_closed
    atoms: set[Atom] = set()
    if vacuum:
        atoms.add(Atom("VacuumActive" if closed else "VacuumInactive"))
    else:
        atoms.add(Atom("GripperClosed" if closed else "GripperOpen"))
    held = sorted(n for n in (world.welded, world.grasped_handle) if n is not None) if closed else []
    if held:
        atoms.add(Atom("VacuumAttached" if vacuum else "GripperHolding", (held[0],)))
        return atoms
    if not closed:
        around = sorted(
            n for n in world.object_names if world.scene_object(n).kind not in NOT_SURROUNDED and world.in_hand(n)
        )
        if around:
            atoms.add(Atom("VacuumAligned" if vacuum else "GripperSurrounding", (around[0],)))
    return atoms


def _joint_atoms(world: WorldView, objects: dict[str, SceneObject], previous: State | None) -> set[Atom]:
    atoms: set[Atom] = set()
    for name, obj in objects.items():
        if obj.kind not in ARTICULATED:
            continue
        q, rng = world.joint_position(name), world.joint_range(name)
        if is_closed(q, rng):
            atoms.add(Atom("Closed", (name,)))
        elif is_open(q, rng):
            atoms.add(Atom("Open", (name,)))
        elif previous is not None:
            atoms.update(a for a in (Atom("Closed", (name,)), Atom("Open", (name,))) if a in previous)
    return atoms


def _inside_of(objects: dict[str, SceneObject], boxes: dict[str, np.ndarray]) -> dict[str, str]:
    """Each object's smallest container, by unpadded volume (ties: first in scene order)."""
    found: dict[str, str] = {}
    for a, obj_a in objects.items():
        if obj_a.kind is ObjectKind.FLOOR or obj_a.kind in JOINTED:
            continue
        best: tuple[float, str] | None = None
        for c, obj_c in objects.items():
            if c == a or obj_c.kind not in RECEPTACLES or _same_group(obj_a, obj_c):
                continue
            if inside_aabb(boxes[a], boxes[c], obj_c.kind):
                v = volume(boxes[c])
                if best is None or v < best[0]:
                    best = (v, c)
        if best is not None:
            found[a] = best[1]
    return found


def _on_top_of(a: str, objects: dict[str, SceneObject], boxes: dict[str, np.ndarray]) -> list[str]:
    """Supports of `a`: every candidate whose top is (within 1e-5) the highest candidate top."""
    ba = boxes[a]
    ranked: list[tuple[float, float, float, str]] = []
    for s, _obj_s in objects.items():
        if s == a:
            continue
        bs = boxes[s]
        ox, oy = xy_overlap(ba, bs)
        gap = ba[0, 2] - bs[1, 2]
        if (
            ox > ON_TOP_MIN_OVERLAP
            and oy > ON_TOP_MIN_OVERLAP
            and ON_TOP_GAP[0] <= gap <= ON_TOP_GAP[1]
            and ba[0, 2] >= bs[0, 2] - ON_TOP_BELOW_TOLERANCE
            and ba[1, 2] > bs[1, 2]
            and not inside(ba, bs, _NO_PAD, _NO_PAD)
        ):
            ranked.append((float(bs[1, 2]), -abs(float(gap)), ox * oy, s))
    if not ranked:
        return []
    ranked.sort(reverse=True)
    best_top = ranked[0][0]
    return [s for top, _, _, s in ranked if best_top - top <= 1e-5 and not _same_group(objects[a], objects[s])]


def _over_of(w: str, objects: dict[str, SceneObject], boxes: dict[str, np.ndarray]) -> str | None:
    """What lies nearest below the held object, if it is neither touching it nor too far down."""
    bw = boxes[w]
    best: tuple[float, str] | None = None
    for o, obj_o in objects.items():
        if o == w or obj_o.kind.is_handle:
            continue
        gap = float(bw[0, 2] - boxes[o][1, 2])
        if overlaps_xy(bw, boxes[o], XY_TOLERANCE) and gap >= ON_TOP_GAP[0] and (best is None or gap < best[0]):
            best = (gap, o)
    return best[1] if best is not None and OVER_GAP[0] < best[0] <= OVER_GAP[1] else None


def observe(world: WorldView, *, embodiment_atom: bool, previous: State | None = None) -> State:
    """The symbolic state of the world now; `previous` is the last reading, for the joints' hysteresis."""
    objects = {n: world.scene_object(n) for n in world.object_names}
    boxes = {n: world.aabb(n) for n in objects}
    atoms = _effector_atoms(world)
    atoms |= _joint_atoms(world, objects, previous)
    containers = _inside_of(objects, boxes)
    atoms |= {Atom("InsideOf", (a, c)) for a, c in containers.items()}
    supported: set[str] = set()
    for a, obj in objects.items():
        if obj.kind is ObjectKind.FLOOR or obj.kind in JOINTED or a in containers:
            continue
        for s in _on_top_of(a, objects, boxes):
            atoms.add(Atom("OnTopOf", (a, s)))
            supported.add(a)
    welded = world.welded
    if welded is not None and welded in objects and welded not in containers and welded not in supported:
        below = _over_of(welded, objects, boxes)
        if below is not None:
            atoms.add(Atom("OverOf", (welded, below)))
    if (
        "top_drawer" in boxes
        and "bottom_drawer_handle" in boxes
        and overlaps_xy(boxes["top_drawer"], boxes["bottom_drawer_handle"], XY_TOLERANCE)
    ):
        atoms.add(Atom("OnTopOf", ("top_drawer", "bottom_drawer_handle")))
    if embodiment_atom:
        atoms.add(Atom(world.embodiment.atom_name))
    return frozenset(atoms)
