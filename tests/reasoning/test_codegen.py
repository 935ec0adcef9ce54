"""The offline code writer: programs for hand-written procedures of each kind, run against a fake API."""

from __future__ import annotations

import ast
import math

import pytest

from nesycr.embodiment import Embodiment
from nesycr.errors import ReasonerError
from nesycr.policy.check import check_program
from nesycr.reasoning.offline.codegen import write_program
from nesycr.reasoning.offline.codegen_helpers import HELPERS, helper_source
from nesycr.reasoning.protocol import CodeRequest
from nesycr.symbolic import Operator
from tests.reasoning.codegen_fixtures import (
    CABINET,
    FREE_XY,
    LID_FLAT,
    LID_UPRIGHT,
    TABLETOP,
    FakeApi,
    Ops,
    api_names,
    articulate,
    call_names,
    make_op,
    pick_place,
    sweep,
    unstack,
)

G, S = Embodiment.GRIPPER, Embodiment.SUCTION
BOTH = pytest.mark.parametrize("embodiment", [G, S], ids=["gripper", "suction"])
TAKE = {G: "close_gripper", S: "activate_vacuum"}
LET_GO = {G: "open_gripper", S: "deactivate_vacuum"}
HOLD_HANDLE = {G: "grasp_handle", S: "attach_vacuum_handle"}
LET_HANDLE_GO = {G: "release_handle", S: "detach_vacuum_handle"}


def program(procedure: tuple[Operator, ...], embodiment: Embodiment, objects: tuple[str, ...] = ()) -> str:
    return write_program(CodeRequest("do the task", objects, embodiment, procedure, api_reference=""))


def run(procedure: tuple[Operator, ...], embodiment: Embodiment, boxes: dict) -> list:
    source = program(procedure, embodiment)
    checked = check_program(source, api_names(embodiment))
    assert checked.called_api <= api_names(embodiment)
    return FakeApi(boxes, embodiment).run(source)


@BOTH
def test_pick_and_place_into_a_box_spreads_the_cubes(embodiment: Embodiment) -> None:
    calls = run(pick_place(embodiment), embodiment, TABLETOP)
    cycle = ["move_gripper_to", TAKE[embodiment], "move_to_position", LET_GO[embodiment]]
    assert call_names(calls) == cycle * 2
    assert calls[0][1] == ("red_cube",) and calls[4][1] == ("blue_cube",)
    depth = calls[0][2]["depth"]
    assert depth == (pytest.approx(0.015) if embodiment is G else 0.0)
    first, second = calls[2][1][0], calls[6][1][0]
    box = TABLETOP["toy_box"]
    for target in (first, second):
        assert box[0][0] < target[0] < box[1][0] and box[0][1] < target[1] < box[1][1]
    assert first[:2] != second[:2]
    assert first[2] == pytest.approx(box[1][2] + 0.03 + 0.03)


@BOTH
def test_unstacking_puts_the_top_cube_on_a_free_table_spot(embodiment: Embodiment) -> None:
    calls = run(unstack(embodiment), embodiment, TABLETOP)
    cycle = ["move_gripper_to", TAKE[embodiment], "move_to_position", LET_GO[embodiment]]
    assert call_names(calls) == [*cycle[:2], "move_parallel", *cycle[2:], *cycle]
    assert calls[0][1] == ("blue_cube",)
    assert calls[2][1] == ("up", 0.1)  # off the stack first: a short sideways move would not rise
    place = calls[3][1][0]
    hold = 0.015 if embodiment is G else 0.03
    assert place == pytest.approx([*FREE_XY, 0.5 + 0.005 + hold])
    assert calls[5][1] == ("red_cube",)


def test_gripper_sweep_pushes_with_open_fingers_toward_the_tray() -> None:
    calls = run(sweep(G), G, TABLETOP)
    assert call_names(calls) == ["move_gripper_to", "move_parallel"]
    assert calls[0][2]["depth"] == pytest.approx(0.04 / 1.3)
    direction, offset = calls[1][1]
    assert direction == "left"
    assert offset == pytest.approx(0.087 + 0.02)


def test_suction_sweep_drags_the_attached_piece() -> None:
    calls = run(sweep(S), S, TABLETOP)
    assert call_names(calls) == ["move_gripper_to", "activate_vacuum", "move_parallel", "deactivate_vacuum"]
    assert calls[2][1] == ("left", pytest.approx(0.107))


@BOTH
def test_opening_a_lid_lifts_its_handle_over_the_hinge(embodiment: Embodiment) -> None:
    calls = run(articulate(embodiment, "hinge_lid", "hinge_handle", opening=True), embodiment, LID_FLAT)
    names = ["move_gripper_to", HOLD_HANDLE[embodiment], "move_to_position", LET_HANDLE_GO[embodiment]]
    assert call_names(calls) == [*names, "move_parallel"]
    assert calls[0] == ("move_gripper_to", ("hinge_handle",), {"depth": 0.0})
    assert calls[1][1] == ("hinge_handle",)
    target = calls[2][1][0]
    radius = 0.725 - 0.563  # hinge at the body's far top edge, handle centre 0.162 m from it
    assert target == pytest.approx([0.725, 0.2, 0.583 + radius])
    assert calls[2][2] == {"lift_clearance": 0.0}
    assert calls[4][1] == ("up", 0.05)


@BOTH
def test_closing_a_lid_brings_its_handle_onto_the_body_free_edge(embodiment: Embodiment) -> None:
    calls = run(articulate(embodiment, "hinge_lid", "hinge_handle", opening=False), embodiment, LID_UPRIGHT)
    assert call_names(calls)[2] == "move_to_position"
    assert calls[2][1][0] == pytest.approx([0.575, 0.2, 0.58])


@BOTH
@pytest.mark.parametrize("opening", [True, False], ids=["open", "close"])
def test_a_drawer_slides_along_the_line_to_its_handle(embodiment: Embodiment, opening: bool) -> None:
    procedure = articulate(embodiment, "bottom_drawer", "bottom_drawer_handle", opening=opening)
    calls = run(procedure, embodiment, CABINET)
    # A closed drawer's handle is taken in front of its bar, as the expert takes it: pointing down,
    # the tool goes 9 cm over the cabinet's top above the spot 3 cm before the bar, then straight
    # down there, the hand along the bar; an open one's is taken onto its top, coming straight down
    # from that same height over it. Never sideways, never travelling low over the cabinet top.
    # Let go low at the cabinet, the tool rises straight back to that height first.
    reach = ["move_to_position"] * 2 if opening else ["move_to_position", "move_gripper_to"]
    rise, retreat = "move_parallel", "move_parallel"
    names = [*reach, HOLD_HANDLE[embodiment], "move_parallel", LET_HANDLE_GO[embodiment], rise, retreat]
    assert call_names(calls) == names
    assert not any("pointing_to" in kwargs for _, _, kwargs in calls)
    slide = calls[len(reach) + 1]
    direction, travel = slide[1]
    assert direction == ("left" if opening else "right")
    assert travel == pytest.approx(0.85 * 0.145)
    safe = 0.78 + 0.09
    (high,) = calls[0][1]
    assert calls[0][2]["angle"] == pytest.approx(math.pi / 2), "hand along the bar"
    # Risen from the table's top to there before it travels: wherever the last step left it, it
    # crosses the cabinet top above what waits there, not on a slope through it.
    assert calls[0][2]["lift_clearance"] == pytest.approx(safe - 0.5)
    if opening:
        (stand,) = calls[1][1]
        assert high == pytest.approx([0.65, 0.031 - 0.03, safe]), "over the spot before the bar"
        assert stand == pytest.approx([0.65, 0.031 - 0.03, 0.567]), "then down, level with the bar"
        assert calls[1][2]["angle"] == pytest.approx(math.pi / 2)
        assert calls[1][2]["lift_clearance"] == 0.0
        assert calls[5][1] == ("up", pytest.approx(safe - 0.567)), "back over the cabinet top"
    else:
        assert high == pytest.approx([0.65, 0.039, safe]), "over the handle's middle"
        assert calls[1] == ("move_gripper_to", ("bottom_drawer_handle",), {"depth": 0.0}), "then straight down"
        assert calls[5][1] == ("up", pytest.approx(safe - 0.573)), "back over the cabinet top from its top"


ALL_KINDS = {
    "pick_place": (pick_place, TABLETOP),
    "unstack": (unstack, TABLETOP),
    "sweep": (sweep, TABLETOP),
    "lid": (lambda e: articulate(e, "hinge_lid", "hinge_handle", opening=True), LID_FLAT),
    "drawer": (lambda e: articulate(e, "bottom_drawer", "bottom_drawer_handle", opening=False), CABINET),
}


@BOTH
@pytest.mark.parametrize("kind", sorted(ALL_KINDS))
def test_programs_parse_call_only_the_target_api_and_name_each_operator(embodiment: Embodiment, kind: str) -> None:
    procedure = ALL_KINDS[kind][0](embodiment)
    source = program(procedure, embodiment)
    tree = ast.parse(source)
    assert not any(isinstance(n, ast.Import | ast.ImportFrom) for n in ast.walk(tree))
    defined = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    called = {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
    other = api_names(embodiment.other) - api_names(embodiment)
    assert not called & other
    assert called - defined <= api_names(embodiment) | {"abs", "max", "min", "range"}
    for index, op in enumerate(procedure, start=1):
        assert f"# {index}. {op.name}\n" in source
    assert source == program(procedure, embodiment)


RENAME = {
    "floor": "tabletop",
    "toy_box": "crate",
    "red_cube": "thing_a",
    "blue_cube": "thing_b",
    "yellow_cube": "thing_c",
    "green_cube": "thing_d",
    "purple_cube": "thing_e",
    "board": "plank",
    "left_chess_box": "tray_one",
    "right_chess_box": "tray_two",
    "white_rook": "piece_q",
    "hinge_body": "chest",
    "hinge_lid": "chest_top",
    "hinge_handle": "knob",
    "apple": "ball",
    "drawer_body": "cupboard",
    "bottom_drawer": "slot_low",
    "bottom_drawer_handle": "pull_low",
}


def _renamed(op: Operator) -> Operator:
    def lit(literal):  # type: ignore[no-untyped-def]
        atom = literal.atom.substitute(RENAME)
        return type(literal)(atom, literal.positive)

    name = op.name
    for old in sorted(RENAME, key=len, reverse=True):
        name = name.replace(old, RENAME[old])
    return Operator(name, tuple(lit(c) for c in op.preconditions), tuple(lit(e) for e in op.effects))


@BOTH
@pytest.mark.parametrize("kind", sorted(ALL_KINDS))
def test_renaming_every_object_renames_the_program_and_nothing_else(embodiment: Embodiment, kind: str) -> None:
    build, boxes = ALL_KINDS[kind]
    procedure = build(embodiment)
    renamed = tuple(_renamed(op) for op in procedure)
    source, other = program(procedure, embodiment), program(renamed, embodiment)
    expected = source
    for old in sorted(RENAME, key=len, reverse=True):
        expected = expected.replace(f'"{old}"', f'"{RENAME[old]}"')
    for op, new in zip(procedure, renamed, strict=True):
        expected = expected.replace(f". {op.name}\n", f". {new.name}\n")
    assert other == expected
    calls = FakeApi(boxes, embodiment).run(source)
    renamed_boxes = {RENAME[k]: v for k, v in boxes.items()}
    renamed_calls = FakeApi(renamed_boxes, embodiment).run(other)
    assert call_names(renamed_calls) == call_names(calls)
    assert [c[1] for c in renamed_calls] == [
        tuple(RENAME.get(a, a) if isinstance(a, str) else a for a in c[1]) for c in calls
    ]


def test_a_coarse_pick_and_place_operator_is_expanded_into_the_whole_cycle() -> None:
    op = make_op(
        "PutRedCubeInBox", pre=("GripperOpen",), add=("InsideOf red_cube toy_box",), rm=("OnTopOf red_cube floor",)
    )
    calls = run((op,), G, TABLETOP)
    assert call_names(calls) == ["move_gripper_to", "close_gripper", "move_to_position", "open_gripper"]


def test_a_lift_off_the_support_rises_in_place() -> None:
    o = Ops(G)
    lift = make_op(
        "LiftRedCube", pre=("GripperHolding red_cube",), add=("OverOf red_cube floor",), rm=("OnTopOf red_cube floor",)
    )
    calls = run((o.approach("red_cube"), o.grasp("red_cube"), lift), G, TABLETOP)
    assert calls[-1] == ("move_parallel", ("up", 0.1), {})


def test_an_empty_procedure_is_a_program_that_does_nothing() -> None:
    source = program((), S)
    assert FakeApi(TABLETOP, S).run(source) == []
    assert "nothing to do" in source


def _error(procedure: tuple[Operator, ...], embodiment: Embodiment, objects: tuple[str, ...] = ()) -> str:
    with pytest.raises(ReasonerError) as caught:
        program(procedure, embodiment, objects)
    return str(caught.value)


def test_an_effect_of_the_other_end_effector_is_refused_until_the_procedure_is_adapted() -> None:
    message = _error(pick_place(G), S)
    assert "Approach_red_cube" in message and "(GripperSurrounding red_cube)" in message
    assert "adapt" in message


def test_opening_without_a_handle_in_hand_is_refused() -> None:
    message = _error((Ops(G).open_part("bottom_drawer", "bottom_drawer_handle"),), G)
    assert "Open_bottom_drawer" in message and "(Open bottom_drawer)" in message and "handle" in message


def test_a_predicate_the_writer_cannot_move_is_refused_by_name() -> None:
    message = _error((make_op("Stir", add=("Stirred soup",)),), G)
    assert "Stir" in message and "(Stirred soup)" in message


def test_an_operator_whose_effects_ask_for_no_motion_is_refused() -> None:
    message = _error((make_op("Forget", rm=("OnTopOf red_cube floor",)),), G)
    assert "Forget" in message and "(not (OnTopOf red_cube floor))" in message


def test_an_object_missing_from_the_request_is_refused() -> None:
    message = _error(pick_place(G), G, objects=("floor", "toy_box", "red_cube"))
    assert "'blue_cube'" in message and "Approach_blue_cube" in message


def test_moving_two_objects_in_one_operator_is_refused() -> None:
    op = make_op("Both", add=("InsideOf red_cube toy_box", "InsideOf blue_cube toy_box"))
    assert "red_cube" in _error((op,), G) and "at once" in _error((op,), G)


def test_an_approach_does_not_move_what_it_approaches_even_when_that_settles() -> None:
    o = Ops(S)
    settle = make_op(
        "ApproachRookOnBoard", add=("VacuumAligned white_rook", "OnTopOf white_rook board"), rm=("VacuumInactive",)
    )
    drag = o.drag("white_rook", "board", "left_chess_box")
    procedure = (settle, o.grasp("white_rook"), drag, o.release("white_rook"))
    calls = run(procedure, S, TABLETOP)
    assert call_names(calls) == ["move_gripper_to", "activate_vacuum", "move_parallel", "deactivate_vacuum"]


def test_an_approach_reported_on_the_drawer_goes_to_the_handle_grasped_next() -> None:
    o = Ops(G)
    seen = make_op("ApproachDrawer", pre=("GripperOpen",), add=("GripperSurrounding bottom_drawer",))
    grasp = make_op(
        "GraspHandle",
        add=("GripperHolding bottom_drawer_handle", "GripperClosed"),
        rm=("GripperOpen", "GripperSurrounding bottom_drawer"),
    )
    procedure = (seen, grasp, o.open_part("bottom_drawer", "bottom_drawer_handle"))
    calls = run(procedure, G, CABINET)
    assert call_names(calls)[:3] == [*["move_to_position"] * 2, "grasp_handle"]
    assert calls[1][1][0] == pytest.approx([0.65, 0.031 - 0.03, 0.567]), "before the handle, not the drawer"
    assert calls[2] == ("grasp_handle", ("bottom_drawer_handle",), {})


def test_a_handle_grasp_with_no_approach_in_the_procedure_moves_to_the_handle_first() -> None:
    o = Ops(S)
    calls = run((o.grasp("hinge_handle"), o.open_part("hinge_lid", "hinge_handle")), S, LID_FLAT)
    assert call_names(calls) == ["move_gripper_to", "attach_vacuum_handle", "move_to_position"]


def test_taking_hold_again_after_letting_go_reapproaches_the_object() -> None:
    o = Ops(S)
    procedure = (
        o.approach("red_cube"),
        o.grasp("red_cube"),
        o.carry_onto("red_cube", "board", "floor"),
        o.release("red_cube", stays=True),
        o.grasp("red_cube"),
    )
    calls = run(procedure, S, TABLETOP)
    assert call_names(calls)[-2:] == ["move_gripper_to", "activate_vacuum"]


def test_a_landing_the_observer_shows_one_operator_late_is_carried_to_directly() -> None:
    o = Ops(G)
    carried = (o.approach("red_cube"), o.grasp("red_cube"), o.carry_over("red_cube", "floor", "blue_cube"))
    release = o.release("red_cube", stays=True)
    settled = make_op("Settle", add=("OnTopOf red_cube floor",), rm=("GripperSurrounding red_cube",))
    calls = run((*carried, release, settled), G, TABLETOP)
    assert call_names(calls) == [
        "move_gripper_to",
        "close_gripper",
        "move_parallel",
        "move_to_position",
        "open_gripper",
        "move_parallel",
    ]
    assert calls[3][1] == ([*FREE_XY, 0.5 + 0.005 + 0.015],)
    assert calls[5][1] == ("up", 0.05)


def test_a_push_right_after_letting_go_pushes_from_a_fresh_approach() -> None:
    o = Ops(G)
    placed = (o.approach("white_rook"), o.grasp("white_rook"), o.carry_onto("white_rook", "board", "floor"))
    procedure = (*placed, o.release("white_rook", stays=True), o.push("white_rook", "board", "left_chess_box"))
    calls = run(procedure, G, TABLETOP)
    assert call_names(calls)[-2:] == ["move_gripper_to", "move_parallel"]
    assert calls[-2][2]["depth"] == pytest.approx(0.04 / 1.3)


def test_a_fifth_object_goes_one_layer_higher_over_the_first_cell() -> None:
    cubes = ("red_cube", "blue_cube", "yellow_cube", "green_cube", "purple_cube")
    calls = run(pick_place(G, cubes), G, TABLETOP)
    drops = [c[1][0] for c in calls if c[0] == "move_to_position"]
    assert len({tuple(d[:2]) for d in drops[:4]}) == 4
    assert drops[4][:2] == pytest.approx(drops[0][:2])
    assert drops[4][2] == pytest.approx(drops[0][2] + 0.03)


def test_fingers_closed_on_nothing_push_from_behind_like_a_paddle() -> None:
    close = make_op("CloseFingers", pre=("GripperOpen",), add=("GripperClosed",), rm=("GripperOpen",))
    push = make_op("PushRook", add=("InsideOf white_rook left_chess_box",), rm=("OnTopOf white_rook board",))
    calls = run((close, push), G, TABLETOP)
    assert call_names(calls) == ["close_gripper", "move_to_position", "move_parallel"]
    start, yaw = calls[1][1][0], calls[1][2]["angle"]
    assert start == pytest.approx([0.35, 0.2 + 0.009 + 0.015, 0.57 - 0.04 / 1.3])
    assert yaw == pytest.approx(1.5707963)
    # The paddle's face (1 cm ahead of the tool point) stops at the rook's back with its centre over
    # the tray's: the expert's push, and nothing jammed against the tray's far wall.
    assert calls[2][1] == ("left", pytest.approx(0.087 + 0.015 - 0.01))


def test_the_active_cup_starts_a_push_clear_of_its_3_cm_body() -> None:
    """Started 1.5 cm off the piece, as the closed fingers do, the cup came down on it and tipped
    it (stress grid 141421, grip_high 1003)."""
    engage = make_op("ActivateCup", pre=("VacuumInactive",), add=("VacuumActive",), rm=("VacuumInactive",))
    push = make_op("PushRook", add=("InsideOf white_rook left_chess_box",), rm=("OnTopOf white_rook board",))
    calls = run((engage, push), S, TABLETOP)
    assert call_names(calls) == ["activate_vacuum", "move_to_position", "move_parallel"]
    assert calls[1][1][0] == pytest.approx([0.35, 0.2 + 0.009 + 0.035, 0.57 - 0.04 / 1.3])
    assert calls[2][1] == ("left", pytest.approx(0.087 + 0.035 - 0.018)), "the cup tip's 1.8 cm radius"


def test_a_paddle_push_the_observer_caught_half_way_is_one_push() -> None:
    close = make_op("CloseFingers", pre=("GripperOpen",), add=("GripperClosed",), rm=("GripperOpen",))
    leave = make_op("ShiftRook", pre=("GripperClosed", "OnTopOf white_rook board"), rm=("OnTopOf white_rook board",))
    arrive = make_op("ShiftRookIntoTray", pre=("GripperClosed",), add=("InsideOf white_rook left_chess_box",))
    calls = run((close, leave, arrive), G, TABLETOP)
    assert call_names(calls) == ["close_gripper", "move_to_position", "move_parallel"]
    assert calls[2][1][0] == "left"


def test_an_object_leaving_its_support_with_no_push_after_it_is_still_refused() -> None:
    close = make_op("CloseFingers", pre=("GripperOpen",), add=("GripperClosed",), rm=("GripperOpen",))
    leave = make_op("ShiftRook", pre=("GripperClosed",), rm=("OnTopOf white_rook board",))
    message = _error((close, leave), G)
    assert "ShiftRook" in message and "no motion" in message


def test_fingers_closed_right_after_letting_go_rise_first_so_they_do_not_take_it_again() -> None:
    close = make_op("CloseFingers", pre=("GripperOpen",), add=("GripperClosed",), rm=("GripperOpen",))
    push = make_op("PushRook", add=("InsideOf white_rook left_chess_box",), rm=("OnTopOf white_rook board",))
    procedure = (*pick_place(G, ("red_cube",)), close, push)
    calls = run(procedure, G, TABLETOP)
    names = call_names(calls)
    assert names[3:7] == ["open_gripper", "move_parallel", "close_gripper", "move_to_position"]
    assert calls[4][1] == ("up", pytest.approx(0.10))


OVERHUNG_CABINET: dict[str, list[list[float]]] = {
    **CABINET,
    "top_drawer": [[0.589, 0.17, 0.642], [0.711, 0.315, 0.764]],
    "top_drawer_handle": [[0.62, 0.154, 0.697], [0.68, 0.17, 0.709]],
    "cyl": [[0.30, -0.02, 0.5], [0.34, 0.02, 0.56]],
}
"""The open bottom drawer (y 0.047-0.192) under the cabinet body and the closed top drawer (from
y 0.17) and its handle (from y 0.154): only y 0.047-0.154 of it is open from above."""


@BOTH
def test_a_drop_into_a_drawer_goes_over_its_open_part_hand_along_it(embodiment: Embodiment) -> None:
    o = Ops(embodiment)
    procedure = (o.approach("cyl"), o.grasp("cyl"), o.carry_over("cyl", "bottom_drawer", "floor"))
    procedure += (o.drop_in("cyl", "bottom_drawer"),)
    drop = next(c for c in run(procedure, embodiment, OVERHUNG_CABINET) if c[0] == "move_to_position")
    (x, y, z), yaw = drop[1][0], drop[2]["angle"]
    assert 0.589 + 0.01 <= x <= 0.711 - 0.01
    assert 0.047 + 0.01 <= y <= 0.154 - 0.01, "under the top drawer's handle or the cabinet"
    assert z == pytest.approx(0.632 + 0.03 + 0.06)
    assert yaw == pytest.approx(1.5707963267948966), "the open part is longer in x: the hand lies along x"


def test_a_lid_standing_at_one_edge_trims_that_edge_only() -> None:
    boxes = {
        **LID_FLAT,
        "hinge_lid": [[0.724, 0.12, 0.58], [0.731, 0.2799999, 0.73]],
        "hinge_handle": [[0.724, 0.17, 0.73], [0.73, 0.23, 0.754]],
    }
    namespace = FakeApi(boxes, G).namespace()
    exec(helper_source("is_table", G) + "\n" + helper_source("open_part", G), namespace)  # the program's own text
    low, high = namespace["open_part"]("hinge_body", "apple")
    body = boxes["hinge_body"]
    assert low == pytest.approx(body[0][:2])
    assert high == pytest.approx([0.724, body[1][1]])


def test_a_lift_the_wrist_cannot_make_in_full_is_made_as_high_as_it_goes() -> None:
    """At the workspace's edge a 10 cm straight lift at the tool's yaw can run out of wrist turn
    (stress grid 40961, affo_high 1004: refused by 0.01 rad); `rise` takes a smaller share instead."""
    from nesycr.errors import MotionError
    from nesycr.policy import Limits, run_policy

    tried: list[float] = []

    def move_parallel(move_dir: str, offset: float, pointing_to: str = "down") -> None:
        tried.append(round(offset, 4))
        if offset > 0.06:
            raise MotionError(f"target {offset} m up is out of the gripper robot's reach")

    source = helper_source("rise", Embodiment.GRIPPER) + "\n\nrise(0.1)\nrise(0.05)\n"
    limits = Limits(cpu_seconds=5, wall_seconds=20, memory_mb=128, max_api_calls=100, max_output_bytes=8192)
    outcome = run_policy(source, {"move_parallel": move_parallel}, limits)
    assert outcome.status.value == "completed", outcome.message
    assert tried == [0.1, 0.075, 0.05, 0.05]
    source = helper_source("rise", Embodiment.GRIPPER) + "\n\nrise(0.4)\n"
    failing = run_policy(source, {"move_parallel": move_parallel}, limits)
    assert failing.status.value != "completed" and "out of the gripper robot's reach" in failing.message


def test_every_helper_is_defined_after_the_helpers_it_calls() -> None:
    order = list(HELPERS)
    for name, calls in HELPERS.items():
        assert all(order.index(called) < order.index(name) for called in calls), name
        called = {other for other in order if other != name and f"{other}(" in helper_source(name, G)}
        assert called <= set(calls), f"{name} calls {sorted(called - set(calls))} without listing them"
