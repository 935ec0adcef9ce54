"""Axis-aligned boxes and the few rotations the scene needs.

Every spatial rule of the benchmark (grounding, InsideOf, OnTopOf, success checks) is a
test on world AABBs, shape (2, 3) as [min, max]; keeping them here gives each notion one
implementation that the observer and the success checks share.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from nesycr.errors import EnvError

Vec3 = tuple[float, float, float]


def as_aabb(box: Sequence[Sequence[float]] | np.ndarray) -> np.ndarray:
    """A checked (2, 3) float array; refuses a box whose min exceeds its max."""
    arr = np.asarray(box, dtype=float)
    if arr.shape != (2, 3):
        raise EnvError(f"an AABB has shape (2, 3) as [min, max], got shape {arr.shape}")
    if np.any(arr[0] > arr[1] + 1e-12):
        raise EnvError(f"AABB min {arr[0].tolist()} exceeds max {arr[1].tolist()}")
    return arr


def aabb_from_center(center: Sequence[float] | np.ndarray, half: Sequence[float] | np.ndarray) -> np.ndarray:
    c = np.asarray(center, dtype=float)
    h = np.abs(np.asarray(half, dtype=float))
    return np.stack([c - h, c + h])


def size(box: np.ndarray) -> np.ndarray:
    return box[1] - box[0]


def center(box: np.ndarray) -> np.ndarray:
    return (box[0] + box[1]) / 2.0


def volume(box: np.ndarray) -> float:
    return float(np.prod(np.clip(box[1] - box[0], 0.0, None)))


def union(boxes: Iterable[np.ndarray]) -> np.ndarray:
    """The smallest box holding every given box; an empty input is an error, not a zero box."""
    items = [np.asarray(b, dtype=float) for b in boxes]
    if not items:
        raise EnvError("union of no boxes: an object needs at least one collision geom")
    stacked = np.stack(items)
    return np.stack([stacked[:, 0].min(axis=0), stacked[:, 1].max(axis=0)])


def translate(box: np.ndarray, offset: Sequence[float]) -> np.ndarray:
    return box + np.asarray(offset, dtype=float)


def xy_overlap(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Signed overlap length along x and y (negative when apart)."""
    ox = min(a[1, 0], b[1, 0]) - max(a[0, 0], b[0, 0])
    oy = min(a[1, 1], b[1, 1]) - max(a[0, 1], b[0, 1])
    return float(ox), float(oy)


def overlaps_xy(a: np.ndarray, b: np.ndarray, tolerance: float = 0.0) -> bool:
    """The xy footprints overlap by more than `tolerance` on both axes (touching is not overlap)."""
    ox, oy = xy_overlap(a, b)
    return ox > tolerance and oy > tolerance


def inside(inner: np.ndarray, outer: np.ndarray, low_pad: Sequence[float], high_pad: Sequence[float]) -> bool:
    """`inner` lies within `outer` widened by `low_pad` below its min and `high_pad` above its max."""
    lo = outer[0] - np.asarray(low_pad, dtype=float)
    hi = outer[1] + np.asarray(high_pad, dtype=float)
    return bool(np.all(inner[0] >= lo) and np.all(inner[1] <= hi))


def rotation_about(axis: Sequence[float], angle: float) -> np.ndarray:
    """Rotation matrix of `angle` radians about a (not necessarily unit) axis."""
    a = np.asarray(axis, dtype=float)
    n = float(np.linalg.norm(a))
    if n == 0.0:
        raise EnvError("rotation about a zero axis")
    x, y, z = a / n
    c, s = np.cos(angle), np.sin(angle)
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def yaw_matrix(yaw: float) -> np.ndarray:
    return rotation_about((0.0, 0.0, 1.0), yaw)


def quat_of(rot: np.ndarray) -> tuple[float, float, float, float]:
    """Unit quaternion (w, x, y, z), MuJoCo's order, of a rotation matrix."""
    m = np.asarray(rot, dtype=float)
    w = np.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2.0
    x = np.sqrt(max(0.0, 1.0 + m[0, 0] - m[1, 1] - m[2, 2])) / 2.0
    y = np.sqrt(max(0.0, 1.0 - m[0, 0] + m[1, 1] - m[2, 2])) / 2.0
    z = np.sqrt(max(0.0, 1.0 - m[0, 0] - m[1, 1] + m[2, 2])) / 2.0
    x = np.copysign(x, m[2, 1] - m[1, 2])
    y = np.copysign(y, m[0, 2] - m[2, 0])
    z = np.copysign(z, m[1, 0] - m[0, 1])
    q = np.array([w, x, y, z])
    q /= np.linalg.norm(q)
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def rotated_half_extents(half_in_frame: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """Half extents of the world AABB of a box with these frame half extents, rotated by `rot`."""
    return np.abs(np.asarray(rot, dtype=float)) @ np.asarray(half_in_frame, dtype=float)


def segment_hits_box(start: np.ndarray, end: np.ndarray, box: np.ndarray) -> bool:
    """Slab test: does the segment start-end meet the axis-aligned box [min, max]?"""
    direction = end - start
    t0, t1 = 0.0, 1.0
    for axis in range(3):
        if abs(direction[axis]) < 1e-12:
            if start[axis] < box[0, axis] or start[axis] > box[1, axis]:
                return False
            continue
        a = (box[0, axis] - start[axis]) / direction[axis]
        b = (box[1, axis] - start[axis]) / direction[axis]
        t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
        if t0 > t1:
            return False
    return True
