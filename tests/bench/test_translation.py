"""Table 10: scores of a state translation, and `nesycr translate` end to end against a local model server."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from nesycr.bench.defaults import DEFAULT_EPISODE
from nesycr.bench.translation import OVERALL, Counts, plan_scenes, score
from nesycr.cli.main import app
from nesycr.env.config import Side, load_config_file
from nesycr.env.scenario import open_scenario
from tests.reasoning.llm_fake_server import FakeVLM, error, stage_of, text_of
from tests.reasoning.llm_testkit import cache_files, running_server


def test_scores_count_each_family_and_all_atoms_pooled() -> None:
    counts = score(
        ["(OnTopOf a floor)", "(OnTopOf b a)", "(GripperOpen)"],
        ["(OnTopOf a floor)", "(OnTopOf b floor)", "(GripperOpen)", "(Open lid)"],
    )
    assert counts["OnTopOf"] == Counts(hits=1, extra=1, missed=1)
    assert counts["GripperOpen"] == Counts(hits=1)
    assert counts["Open"] == Counts(missed=1)
    assert counts[OVERALL] == Counts(hits=2, extra=1, missed=2)
    overall = counts[OVERALL]
    assert overall.precision == pytest.approx(2 / 3) and overall.recall == pytest.approx(2 / 4)
    assert overall.f1 == pytest.approx(2 * (2 / 3) * 0.5 / (2 / 3 + 0.5))
    # a family the answer never names scores 0, not n/a: precision alone has nothing to count
    assert counts["Open"].precision is None and counts["Open"].recall == 0.0 and counts["Open"].f1 == 0.0
    assert Counts(extra=2).f1 == 0.0 and Counts(extra=1, missed=1).f1 == 0.0 and Counts().f1 is None


def _answer(atoms: list[str]) -> str:
    return "Rationale:\nWhat the views show.\nState:\n" + "\n".join(f"- {a}" for a in atoms) + "\n"


def test_translate_scores_two_models_from_the_views_alone_and_resumes(tmp_path: Path) -> None:
    config = tmp_path / "default.json"
    config.write_text(json.dumps([DEFAULT_EPISODE]))
    (scene,) = plan_scenes((load_config_file(config, cell=None),), [0], [Side.SOURCE])
    observed = sorted(str(atom) for atom in open_scenario(scene.side).observe())
    wrong = "(OnTopOf floor red_cube)"
    assert wrong not in observed
    out, cache = tmp_path / "table10", tmp_path / "cache"
    runner = CliRunner()
    with running_server() as server:
        # fake-a misses one atom and invents one; fake/b answers every atom
        fake = FakeVLM().queue(_answer([*observed[1:], wrong]), _answer(observed)).install(server)
        args = ["translate", "--configs", str(config), "--category", "comb_low", "--side", "source"]
        args += ["--model", "fake-a,fake/b", "--base-url", server.url_for("/v1"), "--cache-dir", str(cache)]
        args += ["--out", str(out)]
        result = runner.invoke(app, args)
        assert result.exit_code == 0, result.output
        assert len(fake.bodies) == 2
        again = runner.invoke(app, args)
        assert again.exit_code != 0 and "pass --resume" in " ".join(again.output.split())
        resumed = runner.invoke(app, [*args, "--resume"])
        assert resumed.exit_code == 0, resumed.output
        assert len(fake.bodies) == 2, "a resumed run asks nothing it has"
    for body in fake.bodies:
        assert stage_of(body) == "translate_observation"
        user = body["messages"][1]
        assert "Atoms reported by the scene's state observer" not in text_of(user)
        assert sum(part["type"] == "image_url" for part in user["content"]) == 6
    n = len(observed)
    table = (out / "table10.md").read_text()
    share = f"{(n - 1) / n:.2f}"
    assert f"| fake-a | 1 | 0 | {share} | {share} | {share} |" in table
    assert "| fake/b | 1 | 0 | 1.00 | 1.00 | 1.00 |" in table
    assert "| OnTopOf |" in table
    for folder in ("fake-a", "fake_b"):
        (line,) = [json.loads(x) for x in (out / folder / "translations.jsonl").read_text().splitlines()]
        assert line["observed"] == observed and line["side"] == "source"
        assert cache_files(cache / folder), f"{folder} keeps its own cache"


def test_a_failing_server_ends_the_run_and_leaves_the_scene_to_resume(tmp_path: Path) -> None:
    config = tmp_path / "default.json"
    config.write_text(json.dumps([DEFAULT_EPISODE]))
    out = tmp_path / "t"
    with running_server() as server:
        FakeVLM().queue(*[lambda body, request: error(401, "Incorrect API key provided")] * 4).install(server)
        args = ["translate", "--configs", str(config), "--side", "source", "--model", "fake-a"]
        result = CliRunner().invoke(app, [*args, "--base-url", server.url_for("/v1"), "--out", str(out)])
    assert result.exit_code != 0
    assert "401" in " ".join(result.output.split())
    lines = out / "fake-a" / "translations.jsonl"
    assert not lines.exists() or not lines.read_text().strip(), "no scene is written down as an empty answer"


def test_the_standin_cannot_read_images_and_is_refused_before_any_work(tmp_path: Path) -> None:
    config = tmp_path / "default.json"
    config.write_text(json.dumps([DEFAULT_EPISODE]))
    result = CliRunner().invoke(
        app, ["translate", "--configs", str(config), "--model", "standin", "--out", str(tmp_path / "t")]
    )
    assert result.exit_code != 0
    assert "cannot read images" in " ".join(result.output.split())
