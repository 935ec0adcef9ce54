"""Off-screen views of the scene and set-of-marks name tags.

A VLM reads the demonstration through three fixed cameras (top, front, back; facts §5) and
a second copy of each view with every object's name written next to it, so it can tie what
it sees to the names the API and the symbolic state use. Tags are computed from the
objects' AABB centres projected through the camera, so a test (or a user) can check that
each tag is where its object is.
"""

from __future__ import annotations

import io
import math
import os
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
from PIL import Image, ImageDraw, ImageFont

from nesycr.env.stage import IMAGE_SIZE, VIEWS
from nesycr.errors import EnvError

TAG_FONT_SIZE = 11
TAG_OFFSET_PX = 10
"""Tags sit just below the projected centre, so the object itself stays visible."""
TAG_TEXT_RGB = (255, 40, 40)
TAG_BOX_RGB = (0, 0, 0)
MAX_GEOMS = 10000


@dataclass(frozen=True)
class Tag:
    """One name tag: the projected object centre and the pixel box the label occupies."""

    name: str
    anchor: tuple[float, float]
    """(u, v): column and row of the projected AABB centre, origin at the top-left pixel."""
    box: tuple[int, int, int, int]
    """(left, top, right, bottom) of the black label box, inside the image."""


@dataclass(frozen=True)
class RenderedView:
    """One camera's RGB image and the tags that its tagged copy carries."""

    view: str
    rgb: np.ndarray = field(repr=False)
    tags: tuple[Tag, ...]

    def png(self) -> bytes:
        return encode_png(self.rgb)

    def tagged_png(self) -> bytes:
        return encode_png(draw_tags(self.rgb, self.tags))


def encode_png(rgb: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8), mode="RGB").save(buffer, format="PNG")
    return buffer.getvalue()


def _font() -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    # Pillow ships its default font inside the wheel: nothing is read from the system or the network.
    return ImageFont.load_default(size=TAG_FONT_SIZE)


def draw_tags(rgb: np.ndarray, tags: Sequence[Tag]) -> np.ndarray:
    """A copy of the image with each tag as coloured text on a black box."""
    image = Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8), mode="RGB")
    draw = ImageDraw.Draw(image)
    font = _font()
    for tag in tags:
        left, top, right, bottom = tag.box
        draw.rectangle((left, top, right - 1, bottom - 1), fill=TAG_BOX_RGB)
        draw.text((left + 2, top + 1), tag.name, fill=TAG_TEXT_RGB, font=font)
    return np.asarray(image)


def layout_tags(anchors: Mapping[str, tuple[float, float]], width: int, height: int) -> tuple[Tag, ...]:
    """Place one label per anchor inside the image, moving a label up or down past earlier ones.

    Anchors outside the image get no tag: a name drawn at the border would point at nothing.
    """
    font = _font()
    placed: list[Tag] = []
    for name, (u, v) in anchors.items():
        if not (0.0 <= u < width and 0.0 <= v < height):
            continue
        text_left, _text_top, text_right, text_bottom = font.getbbox(name)
        box_w = int(text_right - text_left) + 4
        box_h = int(text_bottom) + 3
        left = round(u - box_w / 2)
        left = min(max(left, 0), width - box_w)
        base_top = round(v + TAG_OFFSET_PX - box_h / 2)
        box = _free_box(left, base_top, box_w, box_h, (width, height), [t.box for t in placed])
        placed.append(Tag(name=name, anchor=(float(u), float(v)), box=box))
    return tuple(placed)


def _free_box(
    left: int,
    top: int,
    box_w: int,
    box_h: int,
    size: tuple[int, int],
    taken: Sequence[tuple[int, int, int, int]],
) -> tuple[int, int, int, int]:
    """The nearest shift of the box (up to 3 rows and one box width) that overlaps no earlier box.

    When every shift collides (a crowded corner), the unshifted box is kept: a label on top
    of another is still better than a missing one.
    """
    width, height = size
    shifts = sorted(
        ((dx * box_w // 2, dy * box_h) for dx in range(-2, 3) for dy in range(-3, 4)),
        key=lambda s: (s[0] ** 2 + s[1] ** 2, s[1] < 0, s[0] < 0),
    )
    candidates = []
    for dx, dy in shifts:
        x = min(max(left + dx, 0), width - box_w)
        y = min(max(top + dy, 0), height - box_h)
        candidates.append((x, y, x + box_w, y + box_h))
    for box in candidates:
        if not any(_overlap(box, other) for other in taken):
            return box
    return candidates[0]


def _overlap(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def project_points(
    model: mujoco.MjModel, data: mujoco.MjData, camera: str, points: np.ndarray, width: int, height: int
) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates (u, v) and depth in front of the camera for world points, shape (N, 3).

    MuJoCo cameras look along their local -z with +y up; the vertical field of view is fovy.
    A point behind the camera gets depth <= 0 and meaningless pixels.
    """
    cam_id = camera_id(model, camera)
    position = data.cam_xpos[cam_id]
    rotation = data.cam_xmat[cam_id].reshape(3, 3)
    local = (np.asarray(points, dtype=float).reshape(-1, 3) - position) @ rotation
    depth = -local[:, 2]
    focal = (height / 2.0) / math.tan(math.radians(float(model.cam_fovy[cam_id])) / 2.0)
    safe = np.where(depth > 1e-9, depth, 1e-9)
    u = width / 2.0 + focal * local[:, 0] / safe
    v = height / 2.0 - focal * local[:, 1] / safe
    return np.stack([u, v], axis=1), depth


def camera_id(model: mujoco.MjModel, camera: str) -> int:
    cam_id = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera))
    if cam_id < 0:
        names = [model.camera(i).name for i in range(model.ncam)]
        raise EnvError(f"the scene has no camera {camera!r} (it has {names}): build it with the scene's cameras")
    return cam_id


def gl_context(width: int, height: int) -> Any:
    """An off-screen OpenGL context from the backend MUJOCO_GL names (EGL when unset, CGL on macOS).

    The backend is chosen here, when the first renderer opens, not when mujoco was first
    imported, so rendering works whatever imported mujoco before `nesycr.env`.
    """
    backend = os.environ.get("MUJOCO_GL", "").strip().lower() or ("cgl" if sys.platform == "darwin" else "egl")
    try:
        if backend == "egl":
            from mujoco.egl import GLContext
        elif backend == "osmesa":
            from mujoco.osmesa import GLContext  # type: ignore[no-redef]
        elif backend == "cgl":
            from mujoco.cgl import GLContext  # type: ignore[no-redef]
        else:
            from mujoco.glfw import GLContext  # type: ignore[no-redef]
        return GLContext(width, height)
    except Exception as error:
        raise EnvError(
            f"cannot open an off-screen OpenGL context with MUJOCO_GL={backend!r} ({error}); on a headless "
            "Linux machine install EGL (libegl1) or OSMesa (libosmesa6) and set MUJOCO_GL=egl or osmesa"
        ) from error


class Renderer:
    """Renders the three demonstration views of a compiled model at a fixed size.

    One off-screen GL context and MuJoCo render context are reused for every frame; call
    `close` when done, or use the renderer as a context manager.
    """

    def __init__(self, model: mujoco.MjModel, *, size: int = IMAGE_SIZE, views: Sequence[str] = VIEWS) -> None:
        self._cameras = {view: camera_id(model, view) for view in views}
        model.vis.global_.offwidth = max(size, model.vis.global_.offwidth)
        model.vis.global_.offheight = max(size, model.vis.global_.offheight)
        self._model = model
        self._size = size
        self._views = tuple(views)
        self._context = gl_context(size, size)
        self._context.make_current()
        self._scene = mujoco.MjvScene(model, maxgeom=MAX_GEOMS)
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._render_context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._render_context)
        self._rect = mujoco.MjrRect(0, 0, size, size)
        self._closed = False

    @property
    def views(self) -> tuple[str, ...]:
        return self._views

    def rgb(self, data: mujoco.MjData, view: str) -> np.ndarray:
        """One view's image, shape (size, size, 3), uint8, top row first."""
        if self._closed:
            raise EnvError("this renderer is closed; create a new Renderer")
        self._context.make_current()
        self._camera.fixedcamid = self._cameras[view]
        mujoco.mjv_updateScene(
            self._model, data, self._option, None, self._camera, mujoco.mjtCatBit.mjCAT_ALL, self._scene
        )
        mujoco.mjr_render(self._rect, self._scene, self._render_context)
        pixels = np.empty((self._size, self._size, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(pixels, None, self._rect, self._render_context)
        return np.flipud(pixels).copy()

    def render(self, data: mujoco.MjData, centres: Mapping[str, Sequence[float]]) -> dict[str, RenderedView]:
        """Each view's image plus tags for the given {name: world point} (AABB centres)."""
        names = list(centres)
        points = np.array([list(centres[n]) for n in names], dtype=float).reshape(-1, 3)
        result: dict[str, RenderedView] = {}
        for view in self._views:
            rgb = self.rgb(data, view)
            pixels, depth = project_points(self._model, data, view, points, self._size, self._size)
            anchors = {name: (float(pixels[i, 0]), float(pixels[i, 1])) for i, name in enumerate(names) if depth[i] > 0}
            result[view] = RenderedView(view=view, rgb=rgb, tags=layout_tags(anchors, self._size, self._size))
        return result

    def pngs(self, data: mujoco.MjData, centres: Mapping[str, Sequence[float]]) -> dict[str, bytes]:
        """`{view: PNG, view_tagged: PNG}` for every view: the files a keyframe or a scene keeps."""
        out: dict[str, bytes] = {}
        for view, rendered in self.render(data, centres).items():
            out[view] = rendered.png()
            out[f"{view}_tagged"] = rendered.tagged_png()
        return out

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self._render_context.free()
            self._context.free()

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class WorldViews:
    """A `Renderer` bound to one world's state: the `ViewRenderer` a `World` hands out."""

    def __init__(self, renderer: Renderer, data: mujoco.MjData) -> None:
        self._renderer = renderer
        self._data = data

    def pngs(self, centres: Mapping[str, Sequence[float]]) -> dict[str, bytes]:
        return self._renderer.pngs(self._data, centres)

    def close(self) -> None:
        self._renderer.close()

    def __enter__(self) -> WorldViews:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
