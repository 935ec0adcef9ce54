"""What `--video` costs an episode: wall time and disk, with and without films, side by side.

One reference episode per density runs twice in this process, in the same order each time:
once writing its page without films, once with them (`nesycr run`'s default). The films are
the demonstration and the execution from the front and overview cameras, at the film rate,
plus one still per keyframe. Usage (from the repository root):

    .venv/bin/python benchmarks/video_cost.py [--configs ../shared/benchmark/official-configs]
        [--axis comb] [--episode 0]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from nesycr.bench.episode import execute_episode
from nesycr.bench.jobs import EpisodeJob, Video
from nesycr.env.config import load_config_file
from nesycr.env.film import FILM_FPS, FILM_SIZE

DEFAULT_CONFIGS = Path(__file__).resolve().parents[1] / ".." / "shared" / "benchmark" / "official-configs"


def _size(folder: Path, suffixes: tuple[str, ...]) -> int:
    return sum(p.stat().st_size for p in folder.iterdir() if p.suffix in suffixes)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", type=Path, default=DEFAULT_CONFIGS)
    parser.add_argument("--axis", default="comb")
    parser.add_argument("--episode", type=int, default=0, help="index of the episode in each file")
    args = parser.parse_args()
    print(f"films at {FILM_FPS:g} fps, {FILM_SIZE[0]}x{FILM_SIZE[1]}, two cameras, H.264")
    print("| density | episode | total s, no video | total s, video | video s | ratio | films MB | stills MB |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for density in ("low", "medium", "high"):
        config = load_config_file(args.configs / f"{args.axis}_{density}.json")
        episode = config.episodes[args.episode]
        totals: dict[Video, float] = {}
        with tempfile.TemporaryDirectory() as scratch:
            for video in (Video.OFF, Video.ON):
                folder = Path(scratch) / video.value
                job = EpisodeJob.of(config, episode, artifacts_dir=str(folder), video=video)
                result = execute_episode(job).result
                assert result is not None
                totals[video] = result.timings["total"]
                if video is Video.ON:
                    films = _size(folder, (".mp4",)) / 1e6
                    stills = _size(folder, (".jpg",)) / 1e6
                    filming = result.timings["video"]
        off, on = totals[Video.OFF], totals[Video.ON]
        print(
            f"| {density} | {episode.episode_id} | {off:.1f} | {on:.1f} | {filming:.1f} | {on / off:.2f} | "
            f"{films:.2f} | {stills:.2f} |"
        )


if __name__ == "__main__":
    main()
