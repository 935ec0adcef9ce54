"""The renderer on a small hand-built scene: views are not blank, projection hits the object, tags fit
and name only what a view shows, off the objects where there is room."""

from __future__ import annotations

import io
import math

import mujoco
import numpy as np
import pytest
from PIL import Image

from nesycr.env.mujoco.render import IMAGE_SIZE, VIEWS, Renderer, camera_id, draw_tags, layout_tags
from nesycr.errors import EnvError

CAMERAS = {  # facts §5: position, look-at point, vertical field of view
    "top": ((0.5, 0.0, 2.5), (0.49, 0.0, 0.0), 25.0),
    "front": ((2.0, 0.0, 1.0), (0.0, 0.0, 0.5), 30.0),
    "back": ((-1.0, 0.0, 1.0), (1.0, 0.0, 0.5), 30.0),
}


def _look_at(position: tuple[float, ...], target: tuple[float, ...]) -> np.ndarray:
    backward = np.asarray(position, float) - np.asarray(target, float)
    z = backward / np.linalg.norm(backward)
    x = np.cross([0.0, 0.0, 1.0], z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.column_stack([x, y, z]).flatten())
    return quat


def project_points(
    model: mujoco.MjModel, data: mujoco.MjData, camera: str, points: np.ndarray, width: int, height: int
) -> tuple[np.ndarray, np.ndarray]:
    """Pixel (u, v) and depth in front of the camera of world points: MuJoCo cameras look along
    their local -z with +y up, fovy the vertical field of view."""
    cam_id = camera_id(model, camera)
    local = (np.asarray(points, dtype=float).reshape(-1, 3) - data.cam_xpos[cam_id]) @ data.cam_xmat[cam_id].reshape(
        3, 3
    )
    depth = -local[:, 2]
    focal = (height / 2.0) / math.tan(math.radians(float(model.cam_fovy[cam_id])) / 2.0)
    u = width / 2.0 + focal * local[:, 0] / depth
    v = height / 2.0 - focal * local[:, 1] / depth
    return np.stack([u, v], axis=1), depth


def _scene(cube_pos: tuple[float, float, float] = (0.45, 0.1, 0.515)) -> tuple[mujoco.MjModel, mujoco.MjData]:
    spec = mujoco.MjSpec()
    spec.worldbody.add_light(pos=[0.5, 0, 3], dir=[0, 0, -1])
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.5, 1.0, 0.25],
        pos=[0.5, 0, 0.25],
        rgba=[0.7, 0.7, 0.7, 1],
    )
    body = spec.worldbody.add_body(name="red_cube", pos=list(cube_pos))
    body.add_geom(name="red_cube", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.015] * 3, rgba=[1, 0, 0, 1])
    buried = spec.worldbody.add_body(name="buried_cube", pos=[0.6, -0.2, 0.2])  # inside the table
    buried.add_geom(name="buried_cube", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.015] * 3, rgba=[0, 0, 1, 1])
    for name, (pos, target, fovy) in CAMERAS.items():
        spec.worldbody.add_camera(name=name, pos=list(pos), quat=list(_look_at(pos, target)), fovy=fovy)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def _objects(model: mujoco.MjModel) -> dict[str, list[int]]:
    return {name: [model.geom(name).id] for name in ("red_cube", "buried_cube")}


def _red(rgb: np.ndarray) -> np.ndarray:
    r, g, b = (rgb[:, :, i].astype(int) for i in range(3))
    return (r > 100) & (r > g + 60) & (r > b + 60)


def _red_centroid(rgb: np.ndarray) -> tuple[float, float]:
    rows, cols = np.nonzero(_red(rgb))
    assert rows.size > 10, "the red cube is not visible"
    return float(cols.mean()), float(rows.mean())


def test_views_show_the_cube_where_projection_says() -> None:
    model, data = _scene()
    centre = (0.45, 0.1, 0.515)
    with Renderer(model) as renderer:
        views = renderer.render(data, _objects(model))
    assert tuple(views) == VIEWS
    for view in views.values():
        assert view.rgb.shape == (IMAGE_SIZE, IMAGE_SIZE, 3)
        assert view.rgb.std() > 5.0, f"{view.view} view is blank"
        u, v = _red_centroid(view.rgb)
        (pixel,), _ = project_points(model, data, view.view, np.array([centre]), IMAGE_SIZE, IMAGE_SIZE)
        assert abs(pixel[0] - u) < 4.0 and abs(pixel[1] - v) < 4.0, view.view
        (tag,) = view.tags  # the buried cube shows in no view: it gets no tag
        left, top, right, bottom = tag.box
        assert 0 <= left < right <= IMAGE_SIZE and 0 <= top < bottom <= IMAGE_SIZE
        assert tag.name == "red_cube"
        assert _red(view.rgb)[int(tag.anchor[1]), int(tag.anchor[0])], "the tag points at a pixel of its cube"
        assert not _red(view.rgb)[top:bottom, left:right].any(), f"{view.view}: the label hides the cube"


def test_tagged_png_differs_only_around_the_tags() -> None:
    model, data = _scene()
    with Renderer(model, views=("top",)) as renderer:
        view = renderer.render(data, _objects(model))["top"]
    plain = np.asarray(Image.open(io.BytesIO(view.png())))
    tagged = np.asarray(Image.open(io.BytesIO(view.tagged_png())))
    np.testing.assert_array_equal(plain, view.rgb)
    changed_rows, changed_cols = np.nonzero(np.any(plain != tagged, axis=2))
    left, top, right, bottom = view.tags[0].box
    u, v = view.tags[0].anchor  # the label and its leader to the anchor
    assert changed_rows.size > 0
    assert changed_rows.min() >= min(top, v - 1) and changed_rows.max() <= max(bottom - 1, v + 1)
    assert changed_cols.min() >= min(left, u - 1) and changed_cols.max() <= max(right - 1, u + 1)


def test_tags_do_not_overlap_and_stay_inside() -> None:
    anchors = {f"object_{i}": (380.0, 380.0) for i in range(5)} | {"outside": (-5.0, 10.0)}
    tags = layout_tags(anchors, IMAGE_SIZE, IMAGE_SIZE)
    assert [t.name for t in tags] == [f"object_{i}" for i in range(5)]
    for i, a in enumerate(tags):
        assert a.box[0] >= 0 and a.box[2] <= IMAGE_SIZE and a.box[1] >= 0 and a.box[3] <= IMAGE_SIZE
        for b in tags[i + 1 :]:
            assert not (a.box[0] < b.box[2] and b.box[0] < a.box[2] and a.box[1] < b.box[3] and b.box[1] < a.box[3])
    drawn = draw_tags(np.full((IMAGE_SIZE, IMAGE_SIZE, 3), 255, np.uint8), tags)
    assert (drawn[:, :, 0] > 200).any() and (drawn.sum(axis=2) == 0).any()


def test_a_label_goes_where_it_hides_no_object_when_there_is_room() -> None:
    occupied = np.zeros((IMAGE_SIZE, IMAGE_SIZE), dtype=bool)
    occupied[195:240, 150:250] = True  # a wide object just below the anchor, where a label goes first
    (plain,) = layout_tags({"box": (200.0, 190.0)}, IMAGE_SIZE, IMAGE_SIZE)
    (placed,) = layout_tags({"box": (200.0, 190.0)}, IMAGE_SIZE, IMAGE_SIZE, occupied)
    left, top, right, bottom = plain.box
    assert occupied[top:bottom, left:right].any()
    left, top, right, bottom = placed.box
    assert not occupied[top:bottom, left:right].any()
    assert abs((top + bottom) / 2 - 190) < 50, "and stays near its anchor"


def test_missing_camera_is_a_clear_error() -> None:
    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.1, 0.1])
    model = spec.compile()
    with pytest.raises(EnvError, match="no camera 'top'"):
        Renderer(model)
