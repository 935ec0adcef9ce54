"""The sweep expert stands a misplaced chess piece back on the board upright, for either robot."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.config import ScenarioSide, Side, SubtaskConfig
from nesycr.env.demonstration import record_demonstration
from nesycr.env.expert import run_expert
from nesycr.env.experts.hand import Hand, Primitives
from nesycr.env.experts.sweep import return_to_board
from nesycr.env.tasks.base import Task
from nesycr.env.tasks.sweep import SweepTask

UPRIGHT = 0.9
"""A piece stands when its box is at least this share of its starting height (lying, about half)."""


def _side(embodiment: Embodiment) -> ScenarioSide:
    return ScenarioSide(
        episode_id=0,
        side=Side.SOURCE,
        seed=0,
        subtasks=(SubtaskConfig(task="sweep", variant=0, obst_level=2, multi_level=2),),
        embodiment=embodiment,
        embodiment_atom=True,
    )


@pytest.mark.parametrize("embodiment", [Embodiment.GRIPPER, Embodiment.SUCTION], ids=lambda e: e.value)
def test_misplaced_pieces_stand_on_the_board(embodiment: Embodiment) -> None:
    seen: list[tuple[str, float, list[list[float]], list[list[float]]]] = []

    def only_return(api: Primitives, tasks: Sequence[Task], rng: np.random.Generator) -> None:
        hand = Hand(api)
        (task,) = tasks
        assert isinstance(task, SweepTask) and task.misplaced
        for piece in task.misplaced:
            start_height = hand.height(piece)
            return_to_board(hand, task, piece)
            seen.append((piece, start_height, api.get_obj_bbox(piece), api.get_obj_bbox(task.board)))

    demo = record_demonstration(_side(embodiment), expert=only_return)
    assert demo.result.error is None, demo.result.error
    assert len(seen) == 2
    for piece, start_height, (low, high), (board_low, board_high) in seen:
        assert high[2] - low[2] >= UPRIGHT * start_height, f"{piece} fell over: box {low}..{high}"
        assert abs(low[2] - board_high[2]) < 0.005, f"{piece} is not resting on the board: box {low}..{high}"
        for axis in (0, 1):
            centre = (low[axis] + high[axis]) / 2.0
            assert board_low[axis] < centre < board_high[axis], f"{piece} is off the board: box {low}..{high}"


def test_expert_completes_an_obstructed_sweep_with_the_gripper() -> None:
    demo = record_demonstration(_side(Embodiment.GRIPPER), expert=run_expert)
    assert demo.result.success, demo.result
