"""The final checks after a program or the expert: rounds of steps until every subtask resolved."""

from __future__ import annotations

from nesycr.env.scenario import FINAL_ROUNDS, FINAL_STEPS, LiveScenario
from nesycr.env.tasks.base import Outcome


class StepCounter:
    def __init__(self) -> None:
        self.steps = 0

    def step(self, n: int = 1) -> None:
        self.steps += n


def judge(world: StepCounter, tracker: Tracker) -> tuple[tuple[str, Outcome], ...]:
    live = LiveScenario(side=None, scene=None, world=world, tracker=tracker, api=None)  # type: ignore[arg-type]
    return live.judge()


class Tracker:
    """Resolves once the world has run `needed` steps (a piece that stops rolling then)."""

    def __init__(self, world: StepCounter, needed: int | None) -> None:
        self.world = world
        self.needed = needed

    @property
    def done(self) -> bool:
        return self.needed is not None and self.world.steps >= self.needed

    def finalize(self) -> tuple[tuple[str, Outcome], ...]:
        return (("sweep", Outcome.FULL_SUCCESS if self.done else Outcome.FAIL),)


def test_checks_stop_at_the_first_round_that_resolves_everything() -> None:
    world = StepCounter()
    result = judge(world, Tracker(world, needed=3 * FINAL_STEPS))
    assert result == (("sweep", Outcome.FULL_SUCCESS),)
    assert world.steps == 3 * FINAL_STEPS


def test_a_scene_that_never_settles_is_judged_after_the_last_round() -> None:
    world = StepCounter()
    result = judge(world, Tracker(world, needed=None))
    assert result == (("sweep", Outcome.FAIL),)
    assert world.steps == FINAL_ROUNDS * FINAL_STEPS
