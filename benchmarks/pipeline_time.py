"""Where `nesycr run`'s time goes, per task density: reasoner, symbolic tool, simulation.

The paper's Table 13 splits NeSyCR's running time into VLM inference and symbolic tool
execution; here the reasoner is the offline one, and simulation (recording the
demonstration and executing the program) is the third share. One reference episode per
density, run side by side in one process. Usage (from the repository root):

    .venv/bin/python benchmarks/pipeline_time.py [--configs ../shared/benchmark/official-configs]
        [--axis comb] [--episode 0] [--repeats 1]
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

from nesycr.bench.episode import execute_episode
from nesycr.bench.jobs import EpisodeJob
from nesycr.env.config import load_config_file

DEFAULT_CONFIGS = Path(__file__).resolve().parents[1] / ".." / "shared" / "benchmark" / "official-configs"
KEYS = ("reasoner", "symbolic", "simulation", "total")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", type=Path, default=DEFAULT_CONFIGS)
    parser.add_argument("--axis", default="comb")
    parser.add_argument("--episode", type=int, default=0, help="index of the episode in each file")
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    print("| density | episode | SR | reasoner s | symbolic s | simulation s | total s | symbolic share |")
    print("|---|---|---|---:|---:|---:|---:|---:|")
    for density in ("low", "medium", "high"):
        name = f"{args.axis}_{density}"
        config = load_config_file(args.configs / f"{name}.json")
        episode = config.episodes[args.episode]
        samples: dict[str, list[float]] = {k: [] for k in KEYS}
        success = []
        for _ in range(args.repeats):
            run = execute_episode(EpisodeJob.of(config, episode, seed=0))
            assert run.result is not None
            success.append(run.result.success)
            for k in KEYS:
                samples[k].append(run.result.timings.get(k, 0.0))
        med = {k: statistics.median(v) for k, v in samples.items()}
        share = med["symbolic"] / med["total"] if med["total"] else 0.0
        print(
            f"| {density} | {name} #{episode.episode_id} | {sum(success)}/{len(success)} | {med['reasoner']:.3f} | "
            f"{med['symbolic']:.3f} | {med['simulation']:.2f} | {med['total']:.2f} | {100 * share:.2f}% |"
        )


if __name__ == "__main__":
    main()
