"""The `nesycr` command: a thin face over the library."""

from __future__ import annotations

import typer

from nesycr.cli import bench as bench_cli
from nesycr.cli import collect as collect_cli
from nesycr.cli import grid as grid_cli
from nesycr.cli import render as render_cli
from nesycr.cli import report as report_cli
from nesycr.cli import run as run_cli
from nesycr.cli import translate as translate_cli

app = typer.Typer(
    name="nesycr",
    help="NeSyCR: one demonstration in, robot code for a different setting out.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
run_cli.register(app)
bench_cli.register(app)
report_cli.register(app)
collect_cli.register(app)
render_cli.register(app)
grid_cli.register(app)
translate_cli.register(app)


def main() -> None:
    app()
