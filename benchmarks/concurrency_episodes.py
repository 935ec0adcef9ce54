"""Real benchmark episodes with `--concurrency` above the workers: the same result lines, and the wall time.

Runs the first episodes of a reference config with the VLM reasoner against the tests' fake
model (a local server that answers every stage at once from the prompt's own content, so the
episodes are CPU-bound: the worst case for threads), once with one episode at a time and once
with `--concurrency` of them in threads of one worker process, and compares every result line
apart from timings. Run it twice: the first run records the demonstrations both then read.
Usage (from the repository root):

    .venv/bin/python benchmarks/concurrency_episodes.py [--episodes 4] [--concurrency 4]
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / ".." / "shared" / "benchmark" / "official-configs" / "obst_low.json"


def comparable(path: Path) -> dict[str, dict[str, object]]:
    lines = {}
    for text in path.read_text().splitlines():
        line = json.loads(text)
        line.pop("timings")
        for usage in line["reasoner_usage"].values():
            usage.pop("seconds")
        lines[f"{line['config']}/{line['episode_id']}/{line['seed']}"] = line
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=4)
    parser.add_argument("--concurrency", type=int, default=4)
    parser.add_argument("--demos", type=Path, default=Path(tempfile.gettempdir()) / "nesycr-concurrency-demos")
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT))
    from tests.reasoning.llm_fake_server import FakeVLM
    from tests.reasoning.llm_testkit import running_server

    from nesycr.bench.jobs import EpisodeJob
    from nesycr.bench.runner import run_bench
    from nesycr.env.config import load_config_file

    loaded = load_config_file(CONFIG)
    walls = {}
    with running_server() as server, tempfile.TemporaryDirectory() as scratch:
        FakeVLM().install(server)
        options = {"model": "fake-vlm", "base_url": server.url_for("/v1"), "reference_states": "show"}
        jobs = [
            EpisodeJob.of(loaded, e, seed=0, reasoner="llm", reasoner_options=options, demo_dir=str(args.demos))
            for e in loaded.episodes[: args.episodes]
        ]
        for concurrency in (1, args.concurrency):
            out = Path(scratch) / f"c{concurrency}"
            started = time.perf_counter()
            run_bench(jobs, out, workers=1, concurrency=concurrency, show_progress=False)
            walls[concurrency] = time.perf_counter() - started
            shutil.copy(out / "results.jsonl", Path(scratch) / f"c{concurrency}.jsonl")
        same = comparable(Path(scratch) / "c1.jsonl") == comparable(Path(scratch) / f"c{args.concurrency}.jsonl")
    print(f"{args.episodes} episodes of {CONFIG.name}, 1 worker process, the fake model answering at once")
    print(f"one at a time: {walls[1]:.1f} s; {args.concurrency} in threads: {walls[args.concurrency]:.1f} s")
    print(f"result lines identical apart from timings: {same}")


if __name__ == "__main__":
    main()
