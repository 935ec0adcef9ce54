"""The scripted expert on every side of the reference episodes (or stress grids): success and speed.

For each episode of every config file, the expert runs in the source and in the target side
(seed 0; 15 files, 220 episodes, 440 sides per folder), without rendering, and the script
reports the share of sides where every subtask ended full_success, the wall time per side,
the simulated seconds per wall second, and the sides whose demonstration has side effects
(`nesycr.env.demonstration.cleanliness`), per density. Failures are listed with their reason.
Usage (from the repository root):

    .venv/bin/python benchmarks/expert_sweep.py [--configs FOLDER [FOLDER ...]]
        [--limit N] [--workers N] [--json runs/expert_sweep.json]
    .venv/bin/python benchmarks/expert_sweep.py --recorded RUN/demos [RUN/demos ...]

With --recorded the expert is not run again: the demonstrations a `nesycr bench` run recorded
(the source side of each of its episodes) are read back and reported the same way.

With --workers above 1 the sides run in separate processes; wall time per side is then
measured inside each worker, so the per-side figures stay comparable.
"""

from __future__ import annotations

import argparse
import json
import time
from collections import defaultdict
from collections.abc import Iterable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from nesycr.env.config import ConfigFile, Side, load_config_dir
from nesycr.env.demonstration import Demonstration, is_saved, load, record_demonstration
from nesycr.env.demonstration.cleanliness import side_effects
from nesycr.vocabulary import Cell

DEFAULT_CONFIGS = Path(__file__).resolve().parents[1] / ".." / "shared" / "benchmark" / "official-configs"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", type=Path, nargs="+", default=[DEFAULT_CONFIGS])
    parser.add_argument("--limit", type=int, default=None, help="episodes per file (default: all)")
    parser.add_argument("--workers", type=int, default=1, help="processes (default: 1)")
    parser.add_argument("--json", type=Path, default=None, help="also write every side's record here")
    parser.add_argument("--recorded", type=Path, nargs="+", default=None, help="demonstration folders of bench runs")
    args = parser.parse_args()
    if args.recorded is not None:
        folders = sorted(f for root in args.recorded for f in root.glob("*/episode_*") if is_saved(f))
        recorded: list[dict[str, object]] = []
        _collect(map(_recorded_side, folders), recorded)
        print(report(recorded, 0.0))
        return

    sides = [
        (config, episode.episode_id, side)
        for folder in args.configs
        for config in load_config_dir(folder)
        for episode in config.episodes[: args.limit]
        for side in (Side.SOURCE, Side.TARGET)
    ]
    started = time.perf_counter()
    rows: list[dict[str, object]] = []
    if args.workers <= 1:
        _collect(map(_run_side, sides), rows)
    else:
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            _collect(pool.map(_run_side, sides), rows)
    total = time.perf_counter() - started
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=1) + "\n", encoding="utf-8")
    print(report(rows, total))


def _collect(outcomes: Iterable[dict[str, object]], rows: list[dict[str, object]]) -> None:
    """Keep each side's record as it arrives (in order) and print the failures at once."""
    for row in outcomes:
        rows.append(row)
        if not row["success"]:
            print(
                f"FAILED {row['config']} ep{row['episode']} {row['side']}: {row['error'] or row['subtasks']}",
                flush=True,
            )


def _run_side(side_key: tuple[ConfigFile, int, Side]) -> dict[str, object]:
    config, episode_id, side = side_key
    demo = record_demonstration(config.scenario(episode_id, side), config_name=config.name)
    return _row(demo, config.cell.density, episode_id, side.value)


def _recorded_side(folder: Path) -> dict[str, object]:
    demo = load(folder)
    density = Cell.parse(demo.config_name).density if demo.config_name else "?"
    return _row(demo, density, int(folder.name.split("_")[1]), "source")  # episode_<id>_<side>_seed_<seed>


def _row(demo: Demonstration, density: str, episode: object, side: str) -> dict[str, object]:
    """One side's record, whether the expert ran now or a bench run recorded it."""
    result = demo.result
    return {
        "config": demo.config_name,
        "density": density,
        "episode": episode,
        "side": side,
        "embodiment": demo.embodiment.value,
        "success": result.success,
        "subtasks": [list(r) for r in result.subtask_results],
        "error": result.error,
        "keyframes": len(demo.keyframes),
        "side_effects": list(side_effects(demo)),
        "wall_s": result.wall_seconds,
        "sim_s": result.sim_seconds,
    }


def report(rows: list[dict[str, object]], total: float) -> str:
    groups: dict[str, list[dict[str, object]]] = defaultdict(list)
    for row in rows:
        groups[str(row["density"])].append(row)
    lines = [
        "| density | sides | expert success | clean | keyframes / side | wall s / side | sim s / wall s |",
        "|---|---|---|---|---|---|---|",
    ]
    for density in ("low", "medium", "high"):
        part = groups.get(density, [])
        if part:
            lines.append(_line(density, part))
    lines.append(_line("all", rows))
    if total:
        lines.append(f"\nTotal wall time {total:.0f} s for {len(rows)} sides.")
    return "\n".join(lines)


def _line(label: str, rows: list[dict[str, object]]) -> str:
    n = len(rows)
    ok = sum(bool(r["success"]) for r in rows)
    wall = sum(float(r["wall_s"]) for r in rows)
    sim = sum(float(r["sim_s"]) for r in rows)
    frames = sum(int(r["keyframes"]) for r in rows)
    clean = sum(not r.get("side_effects") for r in rows)
    return (
        f"| {label} | {n} | {ok}/{n} ({100.0 * ok / n:.1f}%) | {clean}/{n} | {frames / n:.0f} | {wall / n:.2f} "
        f"| {sim / wall:.1f} |"
    )


if __name__ == "__main__":
    main()
