"""Task specification JSON, the method registry and the no-adaptation control."""

from __future__ import annotations

import pytest

from nesycr.embodiment import Embodiment
from nesycr.errors import ConfigError
from nesycr.methods.nesycr import NeSyCR
from nesycr.methods.no_adaptation import NoAdaptation
from nesycr.methods.problem import Method
from nesycr.methods.registry import make_method, method_names
from nesycr.methods.specification import TaskSpecification
from nesycr.reasoning.offline import OfflineReasoner
from tests.methods.tabletop_demos import HINGE_FACTS, PICK_FACTS, hinge_demo, pick_place_demo, problem


def test_specification_json_round_trip_keeps_operators_and_trace() -> None:
    target = [*HINGE_FACTS, "(Closed hinge_lid)", "(OnTopOf apple hinge_lid)", "(OnTopOf orange floor)"]
    spec = NeSyCR().specify(problem(hinge_demo(), target, embodiment=Embodiment.SUCTION, budget=15))
    assert spec.trace and any(c for op in spec.procedure for c in op.preconditions if "forall" in str(c))
    back = TaskSpecification.from_json(spec.to_json())
    assert back == spec
    assert [op.description for op in back.procedure] == [op.description for op in spec.procedure]


def test_json_that_is_not_a_specification_is_refused() -> None:
    with pytest.raises(ConfigError, match="not a task specification"):
        TaskSpecification.from_json('{"method": "x"}', source="spec.json")
    good = NeSyCR().specify(
        problem(pick_place_demo(), [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube floor)"])
    )
    broken = good.to_json().replace('"(GripperOpen)"', '"(GripperOpen"', 1)
    with pytest.raises(ConfigError, match="does not parse"):
        TaskSpecification.from_json(broken)


def test_registry_builds_every_method_by_name() -> None:
    assert set(method_names()) >= {"nesycr", "no_adaptation"}
    class Asker(OfflineReasoner):
        """Answers free-form questions too, as a VLM does (never asked here)."""

        def ask(self, question: object, read: object) -> object:
            raise AssertionError("not asked")

    for name in method_names():
        options = {"max_tries": 3} if name in ("nesycr", "no_adaptation", "llm_dm") else {"reasoner": Asker()}
        method = make_method(name, **options)
        assert isinstance(method, Method) and method.name == name
    with pytest.raises(ConfigError, match="unknown method 'nesycr2'"):
        make_method("nesycr2")


def test_no_adaptation_passes_the_demonstrated_procedure_unchanged() -> None:
    p = problem(pick_place_demo(), [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube red_cube)"])
    control = NoAdaptation().specify(p)
    adapted = NeSyCR().specify(p)
    model = NoAdaptation().world_model(p)
    assert control.procedure == model.operators and control.method == "no_adaptation"
    assert not control.converged and not control.trace and control.budget_used == 0
    assert adapted.converged and len(adapted.procedure) > len(control.procedure)
