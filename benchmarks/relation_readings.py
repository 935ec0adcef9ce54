"""How many relation readings the world model's rest filter changes in recorded demonstrations.

`nesycr.methods.relation_filter` reads a flickering relation as its neighbours say. On clean
recordings it should change nothing; this counts what it changes, per demonstration folder
tree (a bench run's `demos/`, or a `nesycr collect` folder). Usage (from the repository root):

    .venv/bin/python benchmarks/relation_readings.py runs/ref/demos [more demo folders ...]

Prints, per folder, the demonstrations read, the readings changed, and the demonstrations with
a change.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from nesycr.env.demonstration import load
from nesycr.env.demonstration.storage import MANIFEST
from nesycr.methods.relation_filter import steady_relations


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("roots", type=Path, nargs="+", help="folders holding saved demonstrations, at any depth")
    args = parser.parse_args()
    print("| folder | demonstrations | readings changed | with a change |")
    print("|---|---:|---:|---|")
    for root in args.roots:
        changed: list[tuple[str, int]] = []
        manifests = sorted(root.rglob(MANIFEST))
        for manifest in manifests:
            _, count = steady_relations(load(manifest.parent).states)
            if count:
                changed.append((str(manifest.parent.relative_to(root)), count))
        shown = ", ".join(f"{name} ({count})" for name, count in changed) or "none"
        print(f"| {root} | {len(manifests)} | {sum(c for _, c in changed)} | {shown} |")


if __name__ == "__main__":
    main()
