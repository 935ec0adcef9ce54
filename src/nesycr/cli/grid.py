"""`nesycr grid`: write a stress grid (or, with --reference, our paper grid) as config files.

    nesycr grid --seed 7 --variants 0-999 --out grids/stress7
    nesycr grid --reference --seed 0 --out grids/paper

The files are in the reference's format, `<axis>_<density>.json`, so `nesycr bench DIR` and
`nesycr collect DIR` read them. A stress grid also gets `stress.manifest`, the seed, variants
and first episode id it came from.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from nesycr.cli.choices import check_folder, check_seed
from nesycr.errors import NesycrError

VARIANTS_FORM = "A-B (inclusive, e.g. 0-999) or a single non-negative integer"
_VARIANTS = re.compile(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?")


def parse_variants(text: str) -> range:
    """ "0-999" -> range(0, 1000); "5" -> range(5, 6); anything else is refused with the expected form."""
    match = _VARIANTS.fullmatch(text)
    if match is None:
        raise typer.BadParameter(f"{text!r}: expected {VARIANTS_FORM}")
    start = int(match.group(1))
    last = int(match.group(2)) if match.group(2) is not None else start
    if last < start:
        raise typer.BadParameter(f"{text!r} is an empty range ({last} < {start}); write A-B with A <= B")
    return range(start, last + 1)


def grid_command(
    out: Annotated[Path, typer.Option(help="Folder for the fifteen <axis>_<density>.json files.")],
    seed: Annotated[int, typer.Option(help="Seed of every draw; the same seed gives the same files.")] = 0,
    variants: Annotated[
        range | None,
        typer.Option(
            parser=parse_variants, metavar="A-B", help=f"Variants to draw from: {VARIANTS_FORM} (default 0-999)."
        ),
    ] = None,
    reference: Annotated[
        bool, typer.Option("--reference", help="Write our paper grid (variants 0-3, ids 0-19) instead.")
    ] = False,
    overwrite: Annotated[bool, typer.Option(help="Replace files already in OUT.")] = False,
) -> None:
    """Write a stress grid: the paper's 15 files with wide variants, new episode ids, every obstruction pair."""
    from nesycr.bench.grid import SEEDS, generate_grid, write_grid
    from nesycr.bench.stress import DEFAULT_VARIANTS, STRESS_RECORD, stress_grid, write_stress_grid

    console = Console()
    check_seed(seed, "--seed")
    check_folder(out, "--out")
    if reference and variants is not None:
        raise typer.BadParameter(
            "applies to the stress grid; --reference always uses variants 0-3", param_hint="'--variants'"
        )
    chosen = variants if variants is not None else DEFAULT_VARIANTS
    try:
        if reference:
            paths = write_grid(out, seed, overwrite=overwrite)
            configs = generate_grid(seed)
            what = f"paper grid, seed {seed}"
        else:
            paths = write_stress_grid(out, seed, chosen, overwrite=overwrite)
            configs = stress_grid(seed, chosen)
            what = f"stress grid, seed {seed}, variants {chosen.start}-{chosen.stop - 1}, record {STRESS_RECORD}"
    except NesycrError as error:
        console.print(f"[red]error:[/red] {error}", soft_wrap=True)
        raise typer.Exit(2) from None
    episodes = sum(len(c.episodes) for c in configs)
    console.print(
        f"wrote {len(paths)} files, {episodes} configs, {episodes * len(SEEDS)} scenarios "
        f"(seeds {', '.join(map(str, SEEDS))}) to {out} ({what})",
        soft_wrap=True,
    )


def register(app: typer.Typer) -> None:
    app.command("grid")(grid_command)
