"""Expert for sweep (facts §3.2): return misplaced pieces to the board, then push each into its tray.

The suction robot drags a piece on the cup, as in the reference. The reference's gripper
pushes with open fingers, one narrow pad against a round-based figure, which slides off the
pad's edge about one push in ten; this expert closes the fingers into a paddle across the
push (fingers along x) behind the piece and pushes with that.
"""

from __future__ import annotations

import math

from nesycr.env.experts.hand import Hand
from nesycr.env.tasks.sweep import SweepTask

PUSH_DEPTH_DIVISOR = 1.3
"""The tool goes h/1.3 below the piece top, low enough to push it (facts §3.2)."""
PUSH_OVERSHOOT = 0.02
"""The suction drag ends this far past the tray's centre line (facts §3.2)."""
PADDLE_GAP = 0.015
"""Distance between the paddle (closed fingers, about 2 cm thick) and the piece before the push."""
PADDLE_ABOVE = 0.06
SET_DOWN_ABOVE = 0.003
"""A piece back on the board is let go just above it: dropped from the usual 1 cm, the tall
narrow figures can tip over and then jam against the tray wall when pushed."""
GRASP_DEPTH = 0.5
"""A misplaced piece is taken at half its height (facts §3: h/2)."""
CARRY_LIFT = 0.05
"""A misplaced piece is lifted this far straight out of its tray (above the 26 mm wall and the 30 mm board)."""
CARRY_ABOVE = 0.03
"""It crosses to the board this far above its set-down height, then goes straight down."""


def solve_sweep(hand: Hand, task: SweepTask) -> None:
    api = hand.api
    for piece in task.goal_objects:
        if piece in task.misplaced:
            return_to_board(hand, task, piece)
        tray_y = api.get_obj_pos(task.container_for(piece))[1]
        if hand.suction:
            drag(hand, piece, tray_y)
        else:
            push(hand, piece, tray_y)


def return_to_board(hand: Hand, task: SweepTask, piece: str) -> None:
    """Lift a piece out of the wrong tray and stand it on the board, in short straight moves.

    Lifted a little, carried at the grasp's yaw and lowered straight, a tall narrow figure is
    set down as upright as it was taken; a piece let go tilted falls over and then jams
    against the tray wall when pushed. The fingers stay along the tray's long side (x):
    across it they would land on its walls.
    """
    api = hand.api
    x = api.get_obj_pos(piece)[0]
    y = api.get_obj_pos(task.board)[1]
    carry_z = hand.top(piece) - GRASP_DEPTH * hand.height(piece) + CARRY_LIFT
    hand.pick_at_angle(piece, math.pi / 2, GRASP_DEPTH)
    hand.slide("up", CARRY_LIFT)
    # The set-down height from where the piece hangs now: a suction cup holds it by its top.
    z = hand.top(task.board) + carry_z - float(api.get_obj_bbox(piece)[0][2]) + SET_DOWN_ABOVE
    hand.glide_to([x, y, z + CARRY_ABOVE], angle=math.pi / 2)
    hand.glide_to([x, y, z], angle=math.pi / 2)
    hand.let_go()


def drag(hand: Hand, piece: str, tray_y: float) -> None:
    delta_y = tray_y - hand.api.get_obj_pos(piece)[1]
    hand.move_to(piece, hand.height(piece) / PUSH_DEPTH_DIVISOR)
    hand.take()
    hand.slide("right" if delta_y > 0 else "left", abs(delta_y) + PUSH_OVERSHOOT)
    hand.let_go()


def push(hand: Hand, piece: str, tray_y: float) -> None:
    api = hand.api
    x, y, _ = api.get_obj_pos(piece)
    sign = 1.0 if tray_y > y else -1.0
    start_y = y - sign * (api.get_obj_size(piece)[1] / 2.0 + PADDLE_GAP)
    z = hand.top(piece) - hand.height(piece) / PUSH_DEPTH_DIVISOR
    hand.move_to_position([x, start_y, z + PADDLE_ABOVE], angle=math.pi / 2)
    hand.take()
    hand.glide_to([x, start_y, z], angle=math.pi / 2)
    # The paddle meets the piece after PADDLE_GAP, so this leaves the piece's centre over the tray's.
    hand.slide("right" if sign > 0 else "left", abs(tray_y - y) + PADDLE_GAP)
    hand.let_go()
