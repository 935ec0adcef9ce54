"""Expert for sweep (facts §3.2): return misplaced pieces to the board, then push each into its tray."""

from __future__ import annotations

from nesycr.env.experts.hand import Hand
from nesycr.env.tasks.sweep import SweepTask

PUSH_DEPTH_DIVISOR = 1.3
"""The tool goes h/1.3 below the piece top, low enough to push it (facts §3.2)."""
PUSH_OVERSHOOT = 0.02
SET_DOWN_ABOVE = 0.003
"""A piece back on the board is let go just above it: dropped from the usual 1 cm, the tall
narrow figures can tip over and then jam against the tray wall when pushed."""


def solve_sweep(hand: Hand, task: SweepTask) -> None:
    api = hand.api
    for piece in task.goal_objects:
        if piece in task.misplaced:
            hand.pick(piece)
            x = api.get_obj_pos(piece)[0]
            hand.place(piece, (x, api.get_obj_pos(task.board)[1]), hand.top(task.board), extra=SET_DOWN_ABOVE)
        tray = task.container_for(piece)
        delta_y = api.get_obj_pos(tray)[1] - api.get_obj_pos(piece)[1]
        hand.move_to(piece, hand.height(piece) / PUSH_DEPTH_DIVISOR)
        if hand.suction:
            hand.take()
        hand.slide("right" if delta_y > 0 else "left", abs(delta_y) + PUSH_OVERSHOOT)
        if hand.suction:
            hand.let_go()
