"""Where an episode's time goes: scene building, the demonstration, the method, the program, the checks.

Runs each chosen episode twice, NeSyCR with the offline reasoner, seed 0: once plainly for its
wall time, once under cProfile, from whose cumulative times it reads the parts below (each
part's share is of the profiled total; the profiler inflates Python-heavy parts, so compare
shares of one run, and the plain wall time across runs). Nested parts ("of which") overlap
their parents. Usage (from the repository root):

    .venv/bin/python benchmarks/episode_profile.py --configs ../shared/benchmark/official-configs \
        --cells comb_high,obst_low --episodes 0,1
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time
from pathlib import Path

from nesycr.bench.episode import execute_episode
from nesycr.bench.jobs import EpisodeJob
from nesycr.env.config import load_config_file

PARTS: tuple[tuple[str, str, str], ...] = (
    ("scene building (both sides)", "mujoco/scene.py", "build_scenario"),
    ("world start-up and settling", "mujoco/world.py", "__init__"),
    ("demonstration (expert in the source)", "demonstration/recording.py", "record_demonstration"),
    ("method (world model, adaptation)", "methods/nesycr.py", "specify"),
    ("code synthesis", "methods/synthesis.py", "synthesise"),
    ("program in the target", "policy/sandbox.py", "run_policy"),
    ("final checks (at rest)", "env/scenario.py", "judge"),
    ("of which: physics steps (World.step)", "mujoco/world.py", "step"),
    ("of which: mj_step itself", "~", "<built-in method mujoco._functions.mj_step>"),
    ("of which: success-check hooks", "tasks/composite.py", "update"),
    ("of which: inverse kinematics", "robot/kinematics.py", "solve_from"),
    ("of which: settles after motions", "env/api.py", "_settle"),
)


def _cumulative(stats: pstats.Stats, path: str, name: str) -> float:
    total = 0.0
    for (filename, _, function), row in stats.stats.items():  # type: ignore[attr-defined]
        if function == name and (path == "~" or filename.endswith(path)):
            total += row[3]
    return total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", type=Path, required=True, help="folder of reference-format config files")
    parser.add_argument("--cells", default="comb_high", help="config names, comma-separated")
    parser.add_argument("--episodes", default="0", help="episode indices within each file, comma-separated")
    args = parser.parse_args()
    jobs = []
    for cell in args.cells.split(","):
        loaded = load_config_file(args.configs / f"{cell}.json")
        for index in map(int, args.episodes.split(",")):
            jobs.append((f"{cell} #{index}", EpisodeJob.of(loaded, loaded.episodes[index], seed=0)))
    profiled_total = 0.0
    parts = dict.fromkeys((label for label, _, _ in PARTS), 0.0)
    for label, job in jobs:
        started = time.perf_counter()
        plain = execute_episode(job)
        wall = time.perf_counter() - started
        profile = cProfile.Profile()
        profile.enable()
        started = time.perf_counter()
        execute_episode(job)
        profiled = time.perf_counter() - started
        profile.disable()
        stats = pstats.Stats(profile)
        profiled_total += profiled
        for part, path, name in PARTS:
            parts[part] += _cumulative(stats, path, name)
        success = plain.result is not None and plain.result.success
        print(f"{label}: {wall:.2f} s plain, {profiled:.2f} s profiled, success {success}")
    print("\n| part | seconds per episode (profiled) | share |\n|---|---:|---:|")
    for part, seconds in parts.items():
        print(f"| {part} | {seconds / len(jobs):.2f} | {seconds / profiled_total:.0%} |")
    print(f"| whole episode | {profiled_total / len(jobs):.2f} | 100% |")


if __name__ == "__main__":
    main()
