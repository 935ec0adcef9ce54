"""The scripted expert on every side of the reference episodes: success rate and speed.

For each episode of every config file, the expert runs in the source and in the target side
(seed 0; 15 files, 220 episodes, 440 sides), without rendering, and the script reports the
share of sides where every subtask ended full_success, the wall time per side and the
simulated seconds per wall second, per density. Failures are listed with their reason.
Usage (from the repository root):

    .venv/bin/python benchmarks/expert_sweep.py [--configs ../shared/benchmark/official-configs]
        [--limit N] [--json runs/expert_sweep.json]
"""

from __future__ import annotations

import argparse
import json
import time
from collections import defaultdict
from pathlib import Path

from nesycr.env.config import Side, load_config_dir
from nesycr.env.demonstration import record_demonstration

DEFAULT_CONFIGS = Path(__file__).resolve().parents[1] / ".." / "shared" / "benchmark" / "official-configs"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", type=Path, default=DEFAULT_CONFIGS)
    parser.add_argument("--limit", type=int, default=None, help="episodes per file (default: all)")
    parser.add_argument("--json", type=Path, default=None, help="also write every side's record here")
    args = parser.parse_args()

    rows = []
    started = time.perf_counter()
    for config in load_config_dir(args.configs):
        for episode in config.episodes[: args.limit]:
            for side in (Side.SOURCE, Side.TARGET):
                scenario = config.scenario(episode.episode_id, side)
                demo = record_demonstration(scenario, config_name=config.name)
                result = demo.result
                rows.append(
                    {
                        "config": config.name,
                        "density": config.density,
                        "episode": episode.episode_id,
                        "side": side.value,
                        "embodiment": scenario.embodiment.value,
                        "success": result.success,
                        "subtasks": [list(r) for r in result.subtask_results],
                        "error": result.error,
                        "keyframes": len(demo.keyframes),
                        "wall_s": result.wall_seconds,
                        "sim_s": result.sim_seconds,
                    }
                )
                if not result.success:
                    print(
                        f"FAILED {config.name} ep{episode.episode_id} {side.value}: "
                        f"{result.error or result.subtask_results}",
                        flush=True,
                    )
    total = time.perf_counter() - started
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=1) + "\n", encoding="utf-8")
    print(report(rows, total))


def report(rows: list[dict[str, object]], total: float) -> str:
    groups: dict[str, list[dict[str, object]]] = defaultdict(list)
    for row in rows:
        groups[str(row["density"])].append(row)
    lines = [
        "| density | sides | expert success | keyframes / side | wall s / side | sim s / wall s |",
        "|---|---|---|---|---|---|",
    ]
    for density in ("low", "medium", "high"):
        part = groups.get(density, [])
        if part:
            lines.append(_line(density, part))
    lines.append(_line("all", rows))
    lines.append(f"\nTotal wall time {total:.0f} s for {len(rows)} sides.")
    return "\n".join(lines)


def _line(label: str, rows: list[dict[str, object]]) -> str:
    n = len(rows)
    ok = sum(bool(r["success"]) for r in rows)
    wall = sum(float(r["wall_s"]) for r in rows)
    sim = sum(float(r["sim_s"]) for r in rows)
    frames = sum(int(r["keyframes"]) for r in rows)
    return (
        f"| {label} | {n} | {ok}/{n} ({100.0 * ok / n:.1f}%) | {frames / n:.0f} | {wall / n:.2f} | {sim / wall:.1f} |"
    )


if __name__ == "__main__":
    main()
