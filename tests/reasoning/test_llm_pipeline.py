"""NeSyCR end to end on symbolic states with the VLM reasoner behind a local HTTP server.

The fake model answers every stage from its prompt alone (see `llm_fake_server`), so these
tests check that the prompts carry what each stage needs, that the answers come back as
the pipeline's types, that a recorded run replays with the server stopped, and that
server faults end in recorded outcomes rather than lost episodes.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from nesycr.embodiment import Embodiment
from nesycr.errors import ReasonerError
from nesycr.methods.nesycr import NeSyCR
from nesycr.methods.problem import TransferProblem
from nesycr.methods.synthesis import synthesise
from nesycr.reasoning.llm.settings import LLMSettings
from nesycr.reasoning.offline import OfflineReasoner
from nesycr.symbolic.execution import rollout
from tests.reasoning.llm_fake_server import FakeVLM, error, stage_of
from tests.reasoning.llm_testkit import S0, S1, S2, S3, S4, atoms, reasoner_for, running_server, settings_for

TARGET = atoms(
    "(FingerGripper)",
    "(GripperOpen)",
    "(OnTopOf red_cube floor)",
    "(OnTopOf blue_cube red_cube)",
    "(OnTopOf toy_box floor)",
)
PROBLEM = TransferProblem(
    instruction="Put the cube blocks into the box.",
    demo_states=(S0, S1, S2, S3, S4),
    demo_objects=("floor", "toy_box", "red_cube"),
    target_state=TARGET,
    target_objects=("floor", "toy_box", "red_cube", "blue_cube"),
    embodiment=Embodiment.GRIPPER,
    budget=10,
)


@pytest.mark.parametrize("mode", ["text", "auto"])
def test_nesycr_adapts_through_the_vlm_reasoner_as_the_offline_one_does(mode: str) -> None:
    with running_server() as server:
        fake = FakeVLM().install(server)
        reasoner = reasoner_for(settings_for(server, output_mode=mode))
        spec = NeSyCR(reasoner=reasoner).specify(PROBLEM)
        program = synthesise(spec, reasoner)
    offline = NeSyCR(reasoner=OfflineReasoner()).specify(PROBLEM)
    assert spec.converged
    assert [op.name for op in spec.procedure] == [op.name for op in offline.procedure]
    assert rollout(TARGET, spec.procedure, spec.goal).success
    assert "get_obj_bbox" in program.source
    stages = [stage_of(b) for b in fake.bodies]
    # the four steps go in one label request (label_batch 8)
    assert stages == ["label_transition", "propose_goal", "propose_patch", "write_code"]
    usage = reasoner.usage()
    assert usage["label_transition"].calls == 1 and usage["propose_patch"].calls == 1


def test_a_recorded_run_replays_with_the_server_stopped(tmp_path: Path) -> None:
    with running_server() as server:
        FakeVLM().install(server)
        recording = reasoner_for(settings_for(server, output_mode="auto", cache_dir=tmp_path))
        recorded = NeSyCR(reasoner=recording).specify(PROBLEM)
        recorded_program = synthesise(recorded, recording).source
    replaying = reasoner_for(LLMSettings(model="fake-vlm", output_mode="auto", cache_dir=tmp_path, cache_mode="replay"))
    replayed = NeSyCR(reasoner=replaying).specify(PROBLEM)
    assert replayed.procedure == recorded.procedure
    assert synthesise(replayed, replaying).source == recorded_program
    assert all(u.cached == u.calls for u in replaying.usage().values())


def test_a_failing_server_during_adaptation_is_recorded_in_the_trace() -> None:
    with running_server() as server:
        fake = FakeVLM().install(server)
        reasoner = reasoner_for(settings_for(server, max_retries=0))
        model = NeSyCR(reasoner=reasoner).world_model(PROBLEM)
        fake.queue(*[lambda body, request: error(503, "overloaded")] * 2)
        result = NeSyCR(reasoner=reasoner).adapt(replace(PROBLEM, budget=2), model)
    assert not result.converged and result.used == 2
    assert all("reasoner error" in step.verdict and "HTTP 503" in step.verdict for step in result.trace)
    assert reasoner.usage()["propose_patch"].failures == 2


def test_a_server_gone_before_the_world_model_is_a_reasoner_error_to_record() -> None:
    settings = LLMSettings(base_url="http://127.0.0.1:9/v1", max_retries=0, output_mode="text")
    with pytest.raises(ReasonerError, match="could not be labelled"):
        NeSyCR(reasoner=reasoner_for(settings), max_tries=2).specify(PROBLEM)
