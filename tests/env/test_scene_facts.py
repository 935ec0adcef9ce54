"""The geometry facts the code writer is given: read from the built scene, in the API's frame."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from nesycr.bench.jobs import EpisodeJob
from nesycr.env.config import Side, load_config_file
from nesycr.env.scenario import open_scenario
from nesycr.env.scene_facts import scene_facts

CONFIGS = Path(__file__).resolve().parents[2] / ".." / "shared" / "benchmark" / "official-configs"

pytestmark = pytest.mark.skipif(not CONFIGS.is_dir(), reason="../shared/benchmark is not beside the repository")


def test_a_lid_s_hinge_radius_and_a_drawer_s_direction_and_travel_are_what_the_scene_does() -> None:
    loaded = load_config_file(CONFIGS / "comb_high.json")
    live = open_scenario(EpisodeJob.of(loaded, loaded.episodes[0], seed=0).side(Side.TARGET))
    world = live.world
    facts = scene_facts(world, lambda name: name.upper())
    lines = {line.split(":")[0][2:]: line for line in facts.splitlines() if line.startswith("- ")}
    assert {"HINGE_LID", "HINGE_HANDLE", "TOP_DRAWER", "BOTTOM_DRAWER"} <= set(lines), facts
    assert facts.endswith("and as open from 70% of it.")

    anchor, axis = world.joint_frame("hinge_lid")
    handle = world.aabb("hinge_handle").mean(axis=0)
    offset = handle - anchor
    radius = np.linalg.norm(offset - np.dot(offset, axis) * axis)
    assert f"{radius:.3f} m from the hinge line" in lines["HINGE_HANDLE"]

    low, high = world.joint_range("bottom_drawer")
    assert f"by {high - low:.3f} m from closed to fully open" in lines["BOTTOM_DRAWER"]
    _, slide = world.joint_frame("bottom_drawer")
    said = re.search(r"slides out \w+ \(([+-])(\w)\)", lines["BOTTOM_DRAWER"])
    assert said is not None
    index = "xyz".index(said.group(2))
    assert np.sign(slide[index]) == (1 if said.group(1) == "+" else -1)
    assert abs(slide[index]) > 0.9, "the drawer slides along one of the API's axes"


def test_a_scene_without_lids_or_drawers_has_no_facts() -> None:
    loaded = load_config_file(CONFIGS / "obst_low.json")
    episode = next(e for e in loaded.episodes if all(t.task in {"pick_place", "sweep"} for t in e.target_subtasks))
    live = open_scenario(EpisodeJob.of(loaded, episode, seed=0).side(Side.TARGET))
    assert scene_facts(live.world) == ""
