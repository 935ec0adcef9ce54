"""The README's commands, run through the real CLI."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import typer.main
from typer.testing import CliRunner

from nesycr.bench.defaults import DEFAULT_EPISODE
from nesycr.cli.main import app
from nesycr.env.stage import FILM_CAMERAS
from tests.bench.test_page import check_episode_links, check_episode_page

CONFIGS = Path(__file__).resolve().parents[2] / ".." / "shared" / "benchmark" / "official-configs"
runner = CliRunner()


def test_run_on_the_embedded_defaults(tmp_path: Path) -> None:
    out = tmp_path / "demo"
    result = runner.invoke(app, ["run", "--out", str(out)])
    assert result.exit_code == 0, result.output
    for heading in ("Demonstration", "Counterfactual adaptation", "Procedure: demonstrated", "Program", "Outcome"):
        assert heading in result.output
    assert "SR 1" in result.output
    diff = result.output.split("Procedure: demonstrated")[1].split("Program")[0].splitlines()
    assert any(line.startswith("-") for line in diff) and any(line.startswith("+") for line in diff), diff
    for name in ("specification.json", "program.py", "result.json", "outcome.json", "before_top.png", "after_top.png"):
        assert (out / name).is_file(), name
    page = check_episode_page(out)
    assert {"inserted", "deleted", "rewritten"} & {row[0] for row in page.rows if row}
    films = {f"{phase}_{camera}.mp4" for phase in ("demonstration", "execution") for camera in FILM_CAMERAS}
    assert films <= set(page.links), page.links
    assert "demonstration_keyframe_00.jpg" in page.links


def test_bench_keeps_a_filmed_page_per_failing_episode_and_the_report_links_it(tmp_path: Path) -> None:
    config = tmp_path / "default.json"
    config.write_text(json.dumps([DEFAULT_EPISODE]))
    run_dir = tmp_path / "bench"
    args = ["bench", "--method", "no_adaptation", "--configs", str(config), "--category", "comb_low",
            "--seeds", "0", "--workers", "0", "--out", str(run_dir), "--video", "failures"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    line = json.loads((run_dir / "results.jsonl").read_text())
    assert not line["subtasks"] or any(s["outcome"] == "fail" for s in line["subtasks"])  # no adaptation: it fails
    folder = run_dir / "episodes" / "default" / "episode_0_seed_0_no_adaptation"
    page = check_episode_links(folder)
    assert {"execution_front.mp4", "execution_overview.mp4", "demonstration_overview.mp4"} <= set(page.links)
    assert line["timings"]["video"] > 0

    report = runner.invoke(app, ["report", str(run_dir), "--out", str(tmp_path / "report"), "--html"])
    assert report.exit_code == 0, report.output
    links = check_episode_links(tmp_path / "report").links
    assert "../bench/episodes/default/episode_0_seed_0_no_adaptation/index.html" in links


def test_bench_refuses_a_video_mode_it_does_not_have(tmp_path: Path) -> None:
    config = tmp_path / "default.json"
    config.write_text(json.dumps([DEFAULT_EPISODE]))
    result = runner.invoke(app, ["bench", "--configs", str(config), "--out", str(tmp_path / "b"), "--video", "on"])
    assert result.exit_code == 2 and "give off or failures" in result.output


def test_run_refuses_episode_without_config(tmp_path: Path) -> None:
    result = runner.invoke(app, ["run", "--episode", "3", "--out", str(tmp_path)])
    assert result.exit_code != 0
    assert "--episode needs --config" in result.output


@pytest.mark.skipif(not CONFIGS.is_dir(), reason="../shared/benchmark is not beside the repository")
def test_bench_then_report(tmp_path: Path) -> None:
    run_dir = tmp_path / "bench"
    args = ["bench", "--method", "nesycr", "--configs", str(CONFIGS / "affo_low.json"), "--episodes", "0",
            "--seeds", "0", "--workers", "0", "--out", str(run_dir)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    lines = (run_dir / "results.jsonl").read_text().splitlines()
    assert len(lines) == 1 and json.loads(lines[0])["config"] == "affo_low"
    again = runner.invoke(app, args)
    assert again.exit_code == 2 and "--resume" in again.output
    resumed = runner.invoke(app, [*args, "--resume"])
    assert resumed.exit_code == 0, resumed.output
    assert len((run_dir / "results.jsonl").read_text().splitlines()) == 1
    if json.loads(lines[0])["subtasks"] and all(s["outcome"] != "fail" for s in json.loads(lines[0])["subtasks"]):
        assert not (run_dir / "episodes").exists(), "a successful episode keeps no page"

    report = runner.invoke(app, ["report", str(run_dir), "--out", str(tmp_path / "report")])
    assert report.exit_code == 0, report.output
    assert "Obstruction & Affordance" in (tmp_path / "report" / "report.md").read_text()
    assert (tmp_path / "report" / "success.png").is_file()


def test_bench_needs_exactly_one_source(tmp_path: Path) -> None:
    result = runner.invoke(app, ["bench", "--out", str(tmp_path / "x")])
    assert result.exit_code != 0
    assert "exactly one of --configs" in result.output


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["bench", "--grid", "--method", "demo2cod"], "unknown method 'demo2cod'; choose one of: nesycr"),
        (["bench", "--grid", "--method", "all"], "--method all includes the VLM baselines"),
        (["bench", "--grid", "--method", "nesycr,critic_v"], "critic_v asks a"),
        (["bench", "--grid", "--method", " , "], "--method names no method"),
        (["bench", "--grid", "--concurrency", "0"], "--concurrency 0: give 1 or more"),
        (["bench", "--grid", "--max-rpm", "-3"], "--max-rpm must be a positive number per minute"),
        (["bench", "--grid", "--executor", "slurm"], "--executor 'slurm': give pool or ray"),
        (["bench", "--grid", "--address", "ray://x:1"], "--address is the Ray cluster to join"),
        (["bench", "--grid", "--workers", "0", "--concurrency", "4"], "--concurrency above the workers"),
        (["bench", "--grid", "--reasoner", "bogus"], "unknown reasoner 'bogus'; choose one of: offline, llm"),
        (["bench", "--grid", "--episode-timeout", "-5"], "--episode-timeout must be a positive number"),
        (["bench", "--grid", "--episode-timeout", "nan"], "--episode-timeout must be a positive number"),
        (["bench", "--grid", "--category", "obst_low"], "applies to one config file"),
        (["run", "--method", "bogus"], "unknown method 'bogus'"),
        (["run", "--reasoner", "gpt"], "unknown reasoner 'gpt'"),
        (["run", "--category", "kine_low"], "--category 'kine_low' is not '<axis>_<density>'"),
    ],
)
def test_bad_names_are_refused_before_any_episode_runs(tmp_path: Path, args: list[str], says: str) -> None:
    out = tmp_path / "out"
    result = runner.invoke(app, [*args, "--out", str(out)])
    assert result.exit_code == 2, result.output
    assert says in " ".join(result.output.split()), result.output
    assert not (out / "results.jsonl").exists() and not (out / "result.json").exists()


def test_a_config_file_of_any_name_runs_in_the_cell_its_episodes_or_the_option_give(tmp_path: Path) -> None:
    from nesycr.bench.defaults import DEFAULT_EPISODE
    from nesycr.bench.plan import load_configs
    from nesycr.cli.choices import parse_cell

    mine = tmp_path / "my_tasks.json"
    mine.write_text(json.dumps([DEFAULT_EPISODE]))
    (inferred,) = load_configs(mine)
    assert inferred.name == "my_tasks" and inferred.cell.name == "comb_low"
    (chosen,) = load_configs(mine, cell=parse_cell("comb_high"))
    assert chosen.cell.exploration_budget == 30


def test_one_bench_runs_several_methods_on_the_same_scenarios_and_the_report_gives_each_a_row(tmp_path: Path) -> None:
    config = tmp_path / "default.json"
    config.write_text(json.dumps([DEFAULT_EPISODE]))
    run_dir = tmp_path / "bench"
    args = ["bench", "--method", "nesycr,no_adaptation", "--configs", str(config), "--category", "comb_low",
            "--seeds", "0", "--workers", "0", "--out", str(run_dir)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    lines = [json.loads(line) for line in (run_dir / "results.jsonl").read_text().splitlines()]
    assert [line["method"] for line in lines] == ["nesycr", "no_adaptation"]
    assert "nesycr: SR 100.00" in result.output and "no_adaptation: SR" in result.output
    assert len(list((run_dir / "demos").rglob("manifest.json"))) == 1, "the demonstration is recorded once"

    report = runner.invoke(app, ["report", str(run_dir), "--out", str(tmp_path / "report")])
    assert report.exit_code == 0, report.output
    text = (tmp_path / "report" / "report.md").read_text()
    assert "| Combination | bench/nesycr |" in text and "| Combination | bench/no_adaptation |" in text
    split = text.split("| Run | VLM (s) | Symbolic (s) |")[1]
    assert "| bench/nesycr |" in split and "no_adaptation" not in split, "Table 13 lists the iterative methods"


def test_every_option_help_keeps_its_square_brackets() -> None:
    """Rich reads `[word]` in a help text as markup and drops it: `pip install 'nesycr[ray]'` showed as
    `pip install 'nesycr'`."""
    group = typer.main.get_command(app)
    for name, command in group.commands.items():  # type: ignore[attr-defined]
        bracketed = [
            re.sub(r"\\\[", "[", param.help)
            for param in command.params
            if getattr(param, "help", None) and "[" in param.help
        ]
        if not bracketed:
            continue
        shown = " ".join(runner.invoke(app, [name, "--help"], terminal_width=400).output.split())
        for text in bracketed:
            for word in re.findall(r"\S*\[[^\]\s]+\]\S*", text):
                assert word in shown, f"nesycr {name} --help drops {word!r}"
