"""`nesycr grid` through typer's runner: a stress grid, the paper grid, and refused options."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from nesycr.bench.grid import generate_grid
from nesycr.bench.stress import STRESS_RECORD, stress_grid
from nesycr.cli.grid import parse_variants
from nesycr.cli.main import app
from nesycr.env.config import ConfigFile, load_config_dir


def by_name(files: tuple[ConfigFile, ...]) -> dict[str, ConfigFile]:
    return {f.name: f for f in files}


def test_writes_a_stress_grid(tmp_path: Path) -> None:
    out = tmp_path / "stress"
    result = CliRunner().invoke(app, ["grid", "--seed", "7", "--variants", "0-999", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "15 files, 220 configs, 440 scenarios" in result.output
    assert by_name(load_config_dir(out)) == by_name(stress_grid(7, range(1000)))
    assert json.loads((out / STRESS_RECORD).read_text())["variants"] == [0, 1000]


def test_refuses_to_overwrite_in_one_line(tmp_path: Path) -> None:
    runner = CliRunner()
    args = ["grid", "--seed", "1", "--variants", "5", "--out", str(tmp_path)]
    assert runner.invoke(app, args).exit_code == 0
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert result.output.count("\n") == 1 and "exists" in result.output
    assert runner.invoke(app, [*args, "--overwrite"]).exit_code == 0


def test_reference_writes_the_paper_grid(tmp_path: Path) -> None:
    result = CliRunner().invoke(app, ["grid", "--reference", "--seed", "2", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert by_name(load_config_dir(tmp_path)) == by_name(generate_grid(2))
    assert not (tmp_path / STRESS_RECORD).exists()


@pytest.mark.parametrize(("text", "expected"), [("0-999", range(1000)), (" 3 - 5 ", range(3, 6)), ("7", range(7, 8))])
def test_parse_variants(text: str, expected: range) -> None:
    assert parse_variants(text) == expected


@pytest.mark.parametrize(("text", "says"), [("0..9", "expected A-B"), ("-3", "expected A-B"), ("9-2", "empty")])
def test_bad_variants_are_refused(tmp_path: Path, text: str, says: str) -> None:
    with pytest.raises(typer.BadParameter, match=says):
        parse_variants(text)
    result = CliRunner().invoke(app, ["grid", "--variants", text, "--out", str(tmp_path)], terminal_width=200)
    assert result.exit_code == 2
    assert says in result.output and "--variants" in result.output
    assert not list(tmp_path.iterdir())
