"""Rendering films and keyframe stills from a `FilmTrack`, in the pages' look.

The renderer works on its own copy of the model, so the look of the films (no shadows or
reflections, a soft headlight, a camera free of the scene) changes neither the physics nor
the three reference views a VLM is shown.
"""

from __future__ import annotations

import copy
from collections.abc import Iterator, Sequence

import mujoco
import numpy as np

from nesycr.env.film import FILM_SIZE, FilmTrack
from nesycr.env.mujoco.render import MAX_GEOMS, camera_id, gl_context
from nesycr.env.stage import FILM_CAMERAS, OVERVIEW
from nesycr.errors import EnvError

FILM_SAMPLES = 0
FILM_LIGHT = 0.7
"""The diffuse light of a film's scene lights together, shared among however many the scene has."""
"""No multisampling for the film frames: it triples the cost of a frame under software OpenGL."""


class FilmRenderer:
    """Renders a track's frames from the film cameras; one GL context for every frame."""

    def __init__(self, model: mujoco.MjModel, *, size: tuple[int, int] = FILM_SIZE) -> None:
        self._model = copy.copy(model)
        self._even_light(self._model)
        width, height = size
        self._model.vis.global_.offwidth = max(width, self._model.vis.global_.offwidth)
        self._model.vis.global_.offheight = max(height, self._model.vis.global_.offheight)
        self._model.vis.quality.offsamples = FILM_SAMPLES
        self._data = mujoco.MjData(self._model)
        self._size = size
        self._context = gl_context(self._model.vis.global_.offwidth, self._model.vis.global_.offheight)
        self._context.make_current()
        self._scene = mujoco.MjvScene(self._model, maxgeom=MAX_GEOMS)
        for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION):
            self._scene.flags[flag] = 0
        self._option = mujoco.MjvOption()
        self._render_context = mujoco.MjrContext(self._model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._render_context)
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._cameras = {name: self._camera(name) for name in FILM_CAMERAS}
        self._closed = False

    @staticmethod
    def _even_light(model: mujoco.MjModel) -> None:
        """Soft light from the viewer and from above, no hard shadow: every object reads at every pose."""
        model.light_castshadow[:] = 0
        model.light_diffuse[:] = FILM_LIGHT / max(model.nlight, 1)
        model.light_specular[:] = 0.05
        model.vis.headlight.ambient[:] = 0.38
        model.vis.headlight.diffuse[:] = 0.42
        model.vis.headlight.specular[:] = 0.05

    def _camera(self, name: str) -> mujoco.MjvCamera:
        camera = mujoco.MjvCamera()
        if name == OVERVIEW.name:
            camera.type = mujoco.mjtCamera.mjCAMERA_FREE
            camera.lookat[:] = OVERVIEW.lookat
            camera.distance = OVERVIEW.distance
            camera.azimuth = OVERVIEW.azimuth
            camera.elevation = OVERVIEW.elevation
        else:
            camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
            camera.fixedcamid = camera_id(self._model, name)
        return camera

    def rgb(self, qpos: np.ndarray, camera: str) -> np.ndarray:
        """The scene at joint positions `qpos` from `camera`, shape (height, width, 3), top row first."""
        if self._closed:
            raise EnvError("this film renderer is closed; create a new FilmRenderer")
        if qpos.shape != (self._model.nq,):
            raise EnvError(
                f"a film frame of {qpos.shape[0]} joint positions does not fit this scene's {self._model.nq}: "
                "the track was recorded in another scene"
            )
        self._data.qpos[:] = qpos
        mujoco.mj_kinematics(self._model, self._data)
        mujoco.mj_camlight(self._model, self._data)
        self._context.make_current()
        mujoco.mjv_updateScene(
            self._model, self._data, self._option, None, self._cameras[camera], mujoco.mjtCatBit.mjCAT_ALL, self._scene
        )
        mujoco.mjr_render(self._rect, self._scene, self._render_context)
        width, height = self._size
        pixels = np.empty((height, width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(pixels, None, self._rect, self._render_context)
        return np.flipud(pixels)

    def frames(self, track: FilmTrack, camera: str) -> Iterator[np.ndarray]:
        for qpos in track.qpos:
            yield self.rgb(qpos.astype(np.float64), camera)

    def stills(self, track: FilmTrack, camera: str) -> Sequence[np.ndarray]:
        return [self.rgb(qpos, camera) for qpos in track.marks]

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self._render_context.free()
            self._context.free()

    def __enter__(self) -> FilmRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
