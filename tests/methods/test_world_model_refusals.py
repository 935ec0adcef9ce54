"""The world model mends what the code writer refuses: side effects taught as actions (#11).

Each case is an artefact seen in recorded demonstrations: a lid knocked ajar while the arm
went elsewhere, a fruit that rolled while another was grasped. Without the refusal loop
each one became an operator the code writer refuses, and the whole program was lost.
"""

from __future__ import annotations

import pytest

from nesycr.embodiment import Embodiment
from nesycr.errors import OperatorRefused
from nesycr.methods.specification import TaskSpecification
from nesycr.methods.synthesis import synthesise
from nesycr.methods.world_model import Refusal, build_world_model
from nesycr.reasoning.offline import OfflineReasoner
from nesycr.symbolic.atoms import State
from tests.methods.tabletop_demos import HINGE, HINGE_FACTS, Scene, atoms


def _knocked_ajar() -> Scene:
    """The lid is knocked from Closed to neither while the empty tool moves away (no action)."""
    s = Scene(HINGE, [*HINGE_FACTS, "(Open hinge_lid)", "(OnTopOf apple floor)", "(OnTopOf orange floor)"])
    s.put("apple", "hinge_body").turn("hinge_handle", "hinge_lid", "Closed")
    s._step([], ["(Closed hinge_lid)"])
    return s.clear("orange", "floor")


def _rolled_while_grasping() -> Scene:
    """The apple rolls off the floor onto the body while the orange is grasped: a side effect."""
    s = Scene(HINGE, [*HINGE_FACTS, "(Open hinge_lid)", "(OnTopOf apple floor)", "(OnTopOf orange floor)"])
    s._step(["(GripperSurrounding orange)"])
    s._step(
        ["(GripperClosed)", "(GripperHolding orange)", "(OnTopOf apple hinge_body)"],
        ["(GripperOpen)", "(GripperSurrounding orange)", "(OnTopOf apple floor)"],
    )
    return s.carry("orange", "hinge_body").drop("orange", "hinge_body")


def _knocked_shut_while_carrying() -> Scene:
    """The carried apple's arm knocks the open lid shut on the way to the box: no handle is held."""
    s = Scene(HINGE, [*HINGE_FACTS, "(Open hinge_lid)", "(OnTopOf apple floor)", "(OnTopOf orange floor)"])
    s.pick("apple")
    s._step(["(OverOf apple hinge_body)", "(Closed hinge_lid)"], ["(OnTopOf apple floor)", "(Open hinge_lid)"])
    return s._step(
        ["(OnTopOf apple hinge_lid)", "(GripperOpen)"],
        ["(OverOf apple hinge_body)", "(GripperHolding apple)", "(GripperClosed)"],
    )


def _spec(states: tuple[State, ...], objects: tuple[str, ...], refusals: tuple[Refusal, ...] = ()) -> TaskSpecification:
    model = build_world_model(states, objects, "do the task", OfflineReasoner(), refusals=refusals)
    return TaskSpecification(
        instruction="do the task",
        objects=objects,
        embodiment=Embodiment.GRIPPER,
        procedure=model.operators,
        goal=model.goal,
        model_repairs=tuple(str(r) for r in model.repairs),
    )


def _refusal(states: tuple[State, ...], objects: tuple[str, ...]) -> OperatorRefused:
    with pytest.raises(OperatorRefused) as caught:
        synthesise(_spec(states, objects), OfflineReasoner())
    return caught.value


def test_a_lid_knocked_ajar_is_refused_by_name_then_merged_away() -> None:
    demo = _knocked_ajar()
    states, objects = tuple(demo.states), demo.objects
    refused = _refusal(states, objects)
    assert refused.operator in str(refused)
    model = build_world_model(
        states, objects, "do the task", OfflineReasoner(), refusals=(Refusal(refused.operator, refused.reason),)
    )
    # The lone change has no action of its own: merged into the approach that follows, whose
    # name the lid change then takes, so it is relabelled once more as the approach alone.
    assert [r.kind for r in model.repairs] == ["merged", "relabelled"]
    assert refused.operator not in {op.name for op in model.operators}
    assert not any("hinge_lid" in a.args for op in model.operators[7:] for a in op.add | op.delete)
    assert len(model.states) == len(model.operators) + 1
    spec = _spec(states, objects, (Refusal(refused.operator, refused.reason),))
    program = synthesise(spec, OfflineReasoner())
    assert "close_gripper()" in program.source
    assert spec.model_repairs and refused.operator in spec.model_repairs[0]


def test_a_side_effect_beside_a_real_grasp_is_relabelled_without_it() -> None:
    """The apple's roll is no change the grasp of the orange handled: relabelled before any refusal."""
    demo = _rolled_while_grasping()
    states, objects = tuple(demo.states), demo.objects
    model = build_world_model(states, objects, "do the task", OfflineReasoner())
    assert [r.kind for r in model.repairs] == ["relabelled"]
    assert "side effect" in model.repairs[0].reason and "apple" in model.repairs[0].reason
    relabelled = model.operators[1]
    assert not any("apple" in a.args for a in relabelled.add | relabelled.delete)
    assert atoms("(GripperHolding orange)") <= relabelled.add


def test_refusals_of_operators_the_model_does_not_have_change_nothing() -> None:
    demo = _rolled_while_grasping()
    states, objects = tuple(demo.states), demo.objects
    plain = build_world_model(states, objects, "do the task", OfflineReasoner())
    again = build_world_model(
        states, objects, "do the task", OfflineReasoner(), refusals=(Refusal("NoSuchOperator", "x"),)
    )
    assert again.operators == plain.operators and again.repairs == plain.repairs


def test_a_lid_closed_with_no_handle_held_is_refused_then_relabelled_as_the_carry_alone() -> None:
    demo = _knocked_shut_while_carrying()
    states, objects = tuple(demo.states), demo.objects
    refused = _refusal(states, objects)
    assert "which is no handle" in refused.reason
    refusal = Refusal(refused.operator, refused.reason, refused.effects)
    model = build_world_model(states, objects, "do the task", OfflineReasoner(), refusals=(refusal,))
    assert [r.kind for r in model.repairs] == ["relabelled"]
    carry = next(op for op in model.operators if atoms("(OverOf apple hinge_body)") <= op.add)
    assert not any(a.predicate in ("Open", "Closed") for a in carry.add | carry.delete)
    synthesise(_spec(states, objects, (refusal,)), OfflineReasoner())


def test_a_step_the_labeller_calls_no_robot_action_is_joined_to_its_neighbour_without_a_refusal() -> None:
    from nesycr.errors import NoRobotAction
    from nesycr.methods.world_model import NO_ACTION_LABEL
    from nesycr.reasoning.protocol import TransitionRequest
    from nesycr.symbolic.operators import Operator

    demo = _knocked_ajar()
    states, objects = tuple(demo.states), demo.objects
    plain = build_world_model(states, objects, "do the task", OfflineReasoner())
    ajar = next(t for t, op in enumerate(plain.operators, start=1) if op.delete == atoms("(Closed hinge_lid)"))

    class Careful(OfflineReasoner):
        """Says what a careful model says of the knocked lid: the robot did not do that."""

        def label_transition(self, request: TransitionRequest) -> Operator:
            if request.before - request.after == atoms("(Closed hinge_lid)") and not request.after - request.before:
                raise NoRobotAction("the arm brushed the lid on its way out")
            return super().label_transition(request)

    model = build_world_model(states, objects, "do the task", Careful())
    assert [(r.kind, r.refused, r.reason) for r in model.repairs] == [
        ("merged", NO_ACTION_LABEL, "the arm brushed the lid on its way out")
    ]
    assert len(model.operators) == len(plain.operators) - 1
    assert model.keyframes == plain.keyframes[:ajar] + plain.keyframes[ajar + 1 :]
    assert len(model.states) == len(model.operators) + 1
