"""Films of a side: the world's state at a fixed frame rate, rendered to MP4 after the run.

Rendering every frame while the robot moves would put the renderer on the simulation's
critical path (an episode's simulation is a few seconds; rendering its frames is tens). So
a `Take` only keeps the joint positions every `every` physics steps (a few hundred bytes a
frame); `nesycr.env.scenario.write_film` renders and encodes them afterwards, and only
when the film is wanted (`nesycr bench --video failures` renders failing episodes only).
The stills of the keyframes come from the same states, so page and video agree.
"""

from __future__ import annotations

import io
import itertools
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import numpy as np

from nesycr.errors import EnvError

FILM_FPS = 12.5
"""Frames per simulated second (with the 4 ms physics step: one frame every 20 steps). The arm's tool
moves at most 0.3 m/s, 2.4 cm a frame; a frame costs about 10 ms to render and encode on a CPU, so
25 fps would double the film's cost for little that a viewer sees."""
FILM_SIZE = (480, 360)
"""Width and height of every film frame and keyframe still, in pixels (even, as H.264 needs)."""
FILM_CRF = 26
"""H.264 constant rate factor: near-transparent for these flat-shaded scenes, about 1 MB a minute."""


def frame_interval(timestep: float, fps: float = FILM_FPS) -> int:
    """Physics steps between two frames: the nearest whole number to 1 / (fps * timestep)."""
    if not (timestep > 0 and fps > 0):
        raise EnvError(f"a film needs a positive timestep and frame rate, not {timestep} s and {fps} fps")
    return max(1, round(1.0 / (fps * timestep)))


@dataclass(frozen=True)
class FilmTrack:
    """What a film shows: joint positions per frame, and which frames are the keyframes."""

    qpos: np.ndarray = field(repr=False)
    """Shape (frames, nq), float32: the world's joint positions at each frame."""
    fps: float
    """The frame rate of the film in simulated time: 1 / (every * timestep)."""
    marks: tuple[np.ndarray, ...] = field(default=(), repr=False)
    """The joint positions at each keyframe, in keyframe order (float64, the exact state)."""

    @property
    def frames(self) -> int:
        return int(self.qpos.shape[0])

    @property
    def seconds(self) -> float:
        """Simulated seconds the film covers."""
        return self.frames / self.fps

    def save(self, path: Path) -> None:
        """One compressed NumPy archive, so a cached demonstration can be filmed later."""
        buffer = io.BytesIO()
        marks = np.array(self.marks, dtype=np.float64).reshape(len(self.marks), self.qpos.shape[1])
        np.savez_compressed(buffer, qpos=self.qpos, fps=np.array(self.fps), marks=marks)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(buffer.getvalue())

    @classmethod
    def load(cls, path: Path) -> FilmTrack:
        try:
            with np.load(path) as archive:
                qpos, fps, marks = archive["qpos"], float(archive["fps"]), archive["marks"]
        except (OSError, KeyError, ValueError) as exc:
            raise EnvError(f"{path}: not a film track ({exc}); delete it and record the side again") from exc
        if qpos.ndim != 2 or marks.ndim != 2 or (marks.size and marks.shape[1] != qpos.shape[1]):
            raise EnvError(f"{path}: a film track of shape {qpos.shape} with marks {marks.shape} is torn")
        return cls(qpos=qpos.astype(np.float32), fps=fps, marks=tuple(np.array(m) for m in marks))


class Take:
    """The frames being recorded: the world calls `frame` every `every` steps, a recorder `mark`s keyframes."""

    def __init__(self, every: int, timestep: float, state: Callable[[], np.ndarray]) -> None:
        self.every = every
        self.fps = 1.0 / (every * timestep)
        self._state = state
        self._frames: list[np.ndarray] = []
        self._marks: list[np.ndarray] = []

    def frame(self) -> None:
        self._frames.append(np.array(self._state(), dtype=np.float32))

    def mark(self) -> None:
        """Keep the state now as the next keyframe's still."""
        self._marks.append(np.array(self._state(), dtype=np.float64))

    def track(self) -> FilmTrack:
        width = self._marks[0].size if self._marks else (self._frames[0].size if self._frames else 0)
        qpos = np.array(self._frames, dtype=np.float32).reshape(len(self._frames), width)
        return FilmTrack(qpos=qpos, fps=self.fps, marks=tuple(self._marks))


def write_mp4(path: Path, frames: Iterable[np.ndarray], fps: float, *, crf: int = FILM_CRF) -> int:
    """Encode RGB frames (H, W, 3, uint8) as H.264 in MP4 (yuv420p, plays in every browser); the frame count.

    PyAV's wheel carries its own FFmpeg, so nothing outside Python is needed.
    """
    import av  # imported here: only a film needs the encoder

    stream_of = iter(frames)
    first = next(stream_of, None)
    if first is None:
        raise EnvError(f"{path}: a film needs at least one frame")
    height, width = first.shape[:2]
    if height % 2 or width % 2:
        raise EnvError(f"{path}: H.264 needs even frame sides, not {width}x{height}")
    path.parent.mkdir(parents=True, exist_ok=True)
    count = 0
    with av.open(str(path), mode="w") as container:
        stream = container.add_stream("libx264", rate=Fraction(fps).limit_denominator(1000))
        stream.width, stream.height = width, height
        stream.pix_fmt = "yuv420p"
        stream.options = {"crf": str(crf), "preset": "ultrafast"}
        for rgb in itertools.chain([first], stream_of):
            frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(rgb, dtype=np.uint8), format="rgb24")
            container.mux(stream.encode(frame))
            count += 1
        container.mux(stream.encode())
    return count
