"""The renderer on a small hand-built scene: views are not blank, projection hits the object, tags fit."""

from __future__ import annotations

import io

import mujoco
import numpy as np
import pytest
from PIL import Image

from nesycr.env.mujoco.render import IMAGE_SIZE, VIEWS, Renderer, draw_tags, layout_tags, project_points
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
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.015] * 3, rgba=[1, 0, 0, 1])
    for name, (pos, target, fovy) in CAMERAS.items():
        spec.worldbody.add_camera(name=name, pos=list(pos), quat=list(_look_at(pos, target)), fovy=fovy)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def _red_centroid(rgb: np.ndarray) -> tuple[float, float]:
    r, g, b = (rgb[:, :, i].astype(int) for i in range(3))
    red = (r > 100) & (r > g + 60) & (r > b + 60)
    rows, cols = np.nonzero(red)
    assert rows.size > 10, "the red cube is not visible"
    return float(cols.mean()), float(rows.mean())


def test_views_show_the_cube_where_projection_says() -> None:
    model, data = _scene()
    centre = (0.45, 0.1, 0.515)
    with Renderer(model) as renderer:
        views = renderer.render(data, {"red_cube": centre})
    assert tuple(views) == VIEWS
    for view in views.values():
        assert view.rgb.shape == (IMAGE_SIZE, IMAGE_SIZE, 3)
        assert view.rgb.std() > 5.0, f"{view.view} view is blank"
        u, v = _red_centroid(view.rgb)
        (pixel,), _ = project_points(model, data, view.view, np.array([centre]), IMAGE_SIZE, IMAGE_SIZE)
        assert abs(pixel[0] - u) < 4.0 and abs(pixel[1] - v) < 4.0, view.view
        (tag,) = view.tags
        left, top, right, bottom = tag.box
        assert 0 <= left < right <= IMAGE_SIZE and 0 <= top < bottom <= IMAGE_SIZE
        assert tag.name == "red_cube"


def test_tagged_png_differs_only_around_the_tags() -> None:
    model, data = _scene()
    with Renderer(model, views=("top",)) as renderer:
        view = renderer.render(data, {"red_cube": (0.45, 0.1, 0.515)})["top"]
    plain = np.asarray(Image.open(io.BytesIO(view.png())))
    tagged = np.asarray(Image.open(io.BytesIO(view.tagged_png())))
    np.testing.assert_array_equal(plain, view.rgb)
    changed_rows, changed_cols = np.nonzero(np.any(plain != tagged, axis=2))
    left, top, right, bottom = view.tags[0].box
    assert changed_rows.size > 0
    assert changed_rows.min() >= top and changed_rows.max() < bottom
    assert changed_cols.min() >= left and changed_cols.max() < right


def test_tags_do_not_overlap_and_stay_inside() -> None:
    anchors = {f"object_{i}": (380.0, 380.0) for i in range(5)} | {"outside": (-5.0, 10.0)}
    tags = layout_tags(anchors, IMAGE_SIZE, IMAGE_SIZE)
    assert [t.name for t in tags] == [f"object_{i}" for i in range(5)]
    for i, a in enumerate(tags):
        assert a.box[0] >= 0 and a.box[2] <= IMAGE_SIZE and a.box[1] >= 0 and a.box[3] <= IMAGE_SIZE
        for b in tags[i + 1 :]:
            assert not (
                a.box[0] < b.box[2] and b.box[0] < a.box[2] and a.box[1] < b.box[3] and b.box[1] < a.box[3]
            )
    drawn = draw_tags(np.full((IMAGE_SIZE, IMAGE_SIZE, 3), 255, np.uint8), tags)
    assert (drawn[:, :, 0] > 200).any() and (drawn.sum(axis=2) == 0).any()


def test_missing_camera_is_a_clear_error() -> None:
    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.1, 0.1])
    model = spec.compile()
    with pytest.raises(EnvError, match="no camera 'top'"):
        Renderer(model)
