"""Films: a take keeps the state at the stated rate, the MP4 holds one frame per state, the look is the film's own."""

from __future__ import annotations

from pathlib import Path

import av
import numpy as np
import pytest

from nesycr.bench.defaults import DEFAULT_CONFIG_NAME, DEFAULT_EPISODE
from nesycr.bench.jobs import EpisodeJob
from nesycr.env.config import Side, parse_config
from nesycr.env.demonstration import load, record_demonstration, save
from nesycr.env.film import FILM_FPS, FILM_SIZE, FilmTrack, frame_interval, write_mp4
from nesycr.env.scenario import open_scenario, write_film
from nesycr.env.stage import FILM_CAMERAS
from nesycr.errors import DemonstrationError, EnvError

CONFIG = parse_config([DEFAULT_EPISODE], name=DEFAULT_CONFIG_NAME, source="the built-in scenario")
JOB = EpisodeJob.of(CONFIG, CONFIG.episodes[0])


def _decoded(path: Path) -> tuple[list[np.ndarray], float]:
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        rate = float(stream.average_rate)
        return [frame.to_ndarray(format="rgb24") for frame in container.decode(stream)], rate


def test_the_frame_interval_is_the_nearest_whole_number_of_steps() -> None:
    assert frame_interval(0.004, 12.5) == 20
    assert frame_interval(0.004, 25.0) == 10
    assert frame_interval(0.5, 25.0) == 1
    with pytest.raises(EnvError, match="positive"):
        frame_interval(0.0, 25.0)


def test_a_film_holds_one_frame_per_kept_state_at_the_stated_rate_and_shows_the_arm_moving(tmp_path: Path) -> None:
    side = JOB.side(Side.TARGET)
    live = open_scenario(side)
    take = live.world.film(FILM_FPS)
    take.mark()
    start = live.world.step_count
    live.api.move_to_position([0.45, -0.2, 0.75], pointing_to="down")
    take.mark()
    steps = live.world.step_count - start
    track = take.track()
    every = frame_interval(live.world.timestep)
    # the state at the start, then one frame on every step count divisible by `every`
    expected = 1 + sum(1 for n in range(start + 1, start + steps + 1) if n % every == 0)
    assert track.frames == expected
    assert track.fps == pytest.approx(1.0 / (every * live.world.timestep))
    assert track.seconds == pytest.approx(steps * live.world.timestep, abs=2 * every * live.world.timestep)
    assert len(track.marks) == 2

    files = write_film(side, track, tmp_path, "execution", world=live.world)
    assert set(files) == {f"execution_{c}" for c in FILM_CAMERAS} | {"execution_keyframe_00", "execution_keyframe_01"}
    for camera in FILM_CAMERAS:
        frames, rate = _decoded(files[f"execution_{camera}"])
        assert len(frames) == track.frames
        assert rate == pytest.approx(track.fps)
        assert frames[0].shape == (FILM_SIZE[1], FILM_SIZE[0], 3)
        change = np.abs(frames[-1].astype(int) - frames[0].astype(int)).mean()
        assert change > 1.0, f"the {camera} film does not show the arm moving (mean change {change:.2f})"


def test_the_film_look_changes_neither_the_physics_nor_the_reference_views(tmp_path: Path) -> None:
    side = JOB.side(Side.TARGET)
    live = open_scenario(side)
    before = live.render()
    lights = live.world.model.light_diffuse.copy()
    take = live.world.film(FILM_FPS)
    write_film(side, take.track(), tmp_path, "still", world=live.world)
    assert np.array_equal(live.world.model.light_diffuse, lights)
    assert live.render() == before


def test_a_track_survives_the_disk_and_a_torn_one_is_named(tmp_path: Path) -> None:
    track = FilmTrack(np.arange(12, dtype=np.float32).reshape(3, 4), 12.5, (np.ones(4), np.zeros(4)))
    track.save(tmp_path / "film.npz")
    again = FilmTrack.load(tmp_path / "film.npz")
    assert np.array_equal(again.qpos, track.qpos) and again.fps == 12.5
    assert [m.tolist() for m in again.marks] == [[1.0] * 4, [0.0] * 4]
    (tmp_path / "bad.npz").write_bytes(b"not a film")
    with pytest.raises(EnvError, match="not a film track"):
        FilmTrack.load(tmp_path / "bad.npz")


def test_the_encoder_refuses_what_h264_cannot_hold(tmp_path: Path) -> None:
    with pytest.raises(EnvError, match="at least one frame"):
        write_mp4(tmp_path / "empty.mp4", [], 12.5)
    with pytest.raises(EnvError, match="even"):
        write_mp4(tmp_path / "odd.mp4", [np.zeros((5, 6, 3), np.uint8)], 12.5)
    assert not (tmp_path / "empty.mp4").exists()


def test_a_filmed_demonstration_keeps_its_track_with_one_mark_per_keyframe(tmp_path: Path) -> None:
    demo = record_demonstration(JOB.side(Side.SOURCE), film=True)
    assert demo.film is not None and len(demo.film.marks) == len(demo.keyframes)
    filmed_steps = demo.result.sim_steps - demo.keyframes[0].sim_step  # the film starts after the scene settled
    assert demo.film.seconds == pytest.approx(filmed_steps * demo.result.sim_seconds / demo.result.sim_steps, abs=0.1)
    save(demo, tmp_path)
    loaded = load(tmp_path)
    assert loaded.film is not None and np.array_equal(loaded.film.qpos, demo.film.qpos)
    FilmTrack(demo.film.qpos, demo.film.fps, demo.film.marks[:-1]).save(tmp_path / "film.npz")
    with pytest.raises(DemonstrationError, match="marks"):
        load(tmp_path)
