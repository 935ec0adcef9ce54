"""Off-screen views of the scene and set-of-marks name tags.

A VLM reads the demonstration through three fixed cameras (top, front, back; facts §5) and
a second copy of each view with every object's name written next to it, so it can tie what
it sees to the names the API and the symbolic state use. Which object shows where comes from
a segmentation pass of the same camera: an object the view does not show (hidden under a
lid, behind the arm) gets no tag there, a tag points at a pixel of its object with a short
leader, and its label goes where it hides the fewest pixels of any tagged object.
"""

from __future__ import annotations

import io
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
"""A label's first place is just below its anchor, so the object itself stays visible."""
MIN_VISIBLE_PX = 6
"""An object that shows fewer pixels than this in a view is hidden there and gets no tag."""
TAG_TEXT_RGB = (255, 40, 40)
TAG_BOX_RGB = (0, 0, 0)
MAX_GEOMS = 10000


@dataclass(frozen=True)
class Tag:
    """One name tag: the projected object centre and the pixel box the label occupies."""

    name: str
    anchor: tuple[float, float]
    """(u, v): column and row of a pixel of the object, origin at the top-left pixel."""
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
    """A copy of the image with each tag as coloured text on a black box, and a leader from the
    box to its anchor when the box does not hold the anchor."""
    image = Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8), mode="RGB")
    draw = ImageDraw.Draw(image)
    font = _font()
    for tag in tags:
        left, top, right, bottom = tag.box
        u, v = tag.anchor
        if not (left <= u < right and top <= v < bottom):
            edge = (min(max(u, left), right - 1), min(max(v, top), bottom - 1))
            draw.line((edge, (u, v)), fill=TAG_TEXT_RGB, width=1)
            draw.rectangle((u - 1, v - 1, u + 1, v + 1), fill=TAG_TEXT_RGB)
        draw.rectangle((left, top, right - 1, bottom - 1), fill=TAG_BOX_RGB)
        draw.text((left + 2, top + 1), tag.name, fill=TAG_TEXT_RGB, font=font)
    return np.asarray(image)


def layout_tags(
    anchors: Mapping[str, tuple[float, float]], width: int, height: int, occupied: np.ndarray | None = None
) -> tuple[Tag, ...]:
    """Place one label per anchor inside the image, past earlier labels and, where `occupied`
    (a height x width mask of object pixels) is given, where it hides the fewest of them.

    Anchors outside the image get no tag: a name drawn at the border would point at nothing.
    """
    font = _font()
    hidden = _box_sums(occupied) if occupied is not None else None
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
        box = _free_box(left, base_top, box_w, box_h, (width, height), [t.box for t in placed], hidden)
        placed.append(Tag(name=name, anchor=(float(u), float(v)), box=box))
    return tuple(placed)


def _box_sums(mask: np.ndarray) -> np.ndarray:
    """The summed-area table of a mask, one row and column of zeros first: a box's count in four reads."""
    table = np.zeros((mask.shape[0] + 1, mask.shape[1] + 1), dtype=np.int64)
    table[1:, 1:] = np.cumsum(np.cumsum(mask.astype(np.int64), axis=0), axis=1)
    return table


def _hidden(table: np.ndarray, box: tuple[int, int, int, int]) -> int:
    left, top, right, bottom = box
    return int(table[bottom, right] - table[top, right] - table[bottom, left] + table[top, left])


def _free_box(
    left: int,
    top: int,
    box_w: int,
    box_h: int,
    size: tuple[int, int],
    taken: Sequence[tuple[int, int, int, int]],
    hidden: np.ndarray | None = None,
) -> tuple[int, int, int, int]:
    """The nearest shift of the box (up to 3 rows and one box width) that overlaps no earlier box
    and, with `hidden` (a summed-area table of object pixels), covers the fewest object pixels.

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
    free = [box for box in candidates if not any(_overlap(box, other) for other in taken)]
    if not free:
        return candidates[0]
    if hidden is None:
        return free[0]
    return min(free, key=lambda box: _hidden(hidden, box))  # the first of the least hiding: nearest


def _overlap(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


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

    def geoms(self, data: mujoco.MjData, view: str) -> np.ndarray:
        """Which geom each pixel of one view shows, shape (size, size), -1 where none (top row first)."""
        flags = self._scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
        try:
            ids = self.rgb(data, view).astype(np.int64)
        finally:
            flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = False
        segment = ids[:, :, 0] + ids[:, :, 1] * 256 + ids[:, :, 2] * 65536
        # segment k + 1 is the scene's k-th visual geom; keep only those that are model geoms
        lookup = np.full(max(self._scene.ngeom, int(segment.max())) + 1, -1, dtype=np.int64)
        for k in range(self._scene.ngeom):
            shown = self._scene.geoms[k]
            if shown.objtype == mujoco.mjtObj.mjOBJ_GEOM and shown.segid >= 0:
                lookup[shown.segid + 1] = shown.objid
        return lookup[segment]

    def render(self, data: mujoco.MjData, objects: Mapping[str, Sequence[int]]) -> dict[str, RenderedView]:
        """Each view's image plus a tag for each {name: its geom ids} that the view shows."""
        result: dict[str, RenderedView] = {}
        for view in self._views:
            rgb = self.rgb(data, view)
            shown = self.geoms(data, view)
            masks = {name: np.isin(shown, np.asarray(ids, dtype=np.int64)) for name, ids in objects.items()}
            anchors = {name: _anchor(mask) for name, mask in masks.items() if mask.sum() >= MIN_VISIBLE_PX}
            occupied = np.logical_or.reduce(list(masks.values())) if masks else np.zeros(shown.shape, dtype=bool)
            tags = layout_tags(anchors, self._size, self._size, occupied)
            result[view] = RenderedView(view=view, rgb=rgb, tags=tags)
        return result

    def pngs(self, data: mujoco.MjData, objects: Mapping[str, Sequence[int]]) -> dict[str, bytes]:
        """`{view: PNG, view_tagged: PNG}` for every view: the files a keyframe or a scene keeps."""
        out: dict[str, bytes] = {}
        for view, rendered in self.render(data, objects).items():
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


def _anchor(mask: np.ndarray) -> tuple[float, float]:
    """The object's pixel nearest the centre of its visible pixels (a centre may fall off a ring)."""
    rows, cols = np.nonzero(mask)
    nearest = int(np.argmin((rows - rows.mean()) ** 2 + (cols - cols.mean()) ** 2))
    return float(cols[nearest]), float(rows[nearest])


class WorldViews:
    """A `Renderer` bound to one world's state and objects: the `ViewRenderer` a `World` hands out."""

    def __init__(self, renderer: Renderer, data: mujoco.MjData, geoms: Mapping[str, Sequence[int]]) -> None:
        self._renderer = renderer
        self._data = data
        self._geoms = geoms

    def render(self, names: Sequence[str]) -> dict[str, RenderedView]:
        return self._renderer.render(self._data, {name: self._geoms[name] for name in names})

    def pngs(self, names: Sequence[str]) -> dict[str, bytes]:
        return self._renderer.pngs(self._data, {name: self._geoms[name] for name in names})

    def close(self) -> None:
        self._renderer.close()

    def __enter__(self) -> WorldViews:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
