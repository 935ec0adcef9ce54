"""sweep: push each chess piece into the tray of its colour (white left, black right)."""

from __future__ import annotations

import random
from dataclasses import dataclass

from nesycr.env.config import SubtaskConfig
from nesycr.env.objects import Placed, board, chess_box, chess_piece
from nesycr.env.rules import FLOOR_TOP
from nesycr.env.tasks.base import Offset, Task, check_counts, ground, top_of

PIECE_COUNTS = (1, 2, 3)
FIGURES = ("rook", "knight", "bishop")
PIECE_POOL = tuple(f"{colour}_{figure}" for colour in ("white", "black") for figure in FIGURES)
BOX_OFFSET_Y = 0.087
WRONG_BOX_Z = 0.52
INSTRUCTION = "Sweep each chess piece into the tray of its own colour."


@dataclass(frozen=True, kw_only=True)
class SweepTask(Task):
    board: str = "board"
    left_box: str = "left_chess_box"
    right_box: str = "right_chess_box"
    misplaced: tuple[str, ...] = ()
    """Pieces that start in the wrong tray and must go back on the board first."""

    def container_for(self, obj: str) -> str:
        return self.left_box if obj.startswith("white") else self.right_box

    @property
    def obstacles(self) -> tuple[str, ...]:
        return self.misplaced


def _piece(name: str) -> Placed:
    colour, figure = name.split("_")
    return Placed(chess_piece(colour, figure), (0.0, 0.0, 0.5), free=True)


def build_sweep(config: SubtaskConfig, offset: Offset) -> SweepTask:
    ox, oy = offset
    n = check_counts(config, PIECE_COUNTS)
    rng = random.Random(config.variant)
    board_p = ground(Placed(board(), (ox, oy, 0.0)), FLOOR_TOP)
    right = ground(Placed(chess_box("right", "black"), (ox, oy + BOX_OFFSET_Y, 0.0)), FLOOR_TOP)
    left = ground(Placed(chess_box("left", "white"), (ox, oy - BOX_OFFSET_Y, 0.0)), FLOOR_TOP)
    whites = [p for p in PIECE_POOL if p.startswith("white")]
    blacks = [p for p in PIECE_POOL if p.startswith("black")]
    if n == 1:
        names = [rng.choice(PIECE_POOL)]
    else:
        first = [rng.choice(whites), rng.choice(blacks)]
        rest = [p for p in PIECE_POOL if p not in first]
        names = first + rng.sample(rest, n - 2)
        rng.shuffle(names)
    board_top = top_of(board_p)
    pieces = {
        name: ground(_piece(name), board_top, xy=(ox - 0.085 + 0.17 * (i + 0.5) / n, oy))
        for i, name in enumerate(names)
    }
    wrong: list[str] = []
    if config.obst_level == 1:
        wrong.append(rng.choice(names))
    elif config.obst_level == 2:
        for colour in ("white", "black"):
            of_colour = [p for p in names if p.startswith(colour)]
            if of_colour:
                wrong.append(rng.choice(of_colour))
    for name in wrong:
        x = pieces[name].pos[0]
        y = right.pos[1] if name.startswith("white") else left.pos[1]
        pieces[name] = pieces[name].moved((x, y, WRONG_BOX_Z))
    return SweepTask(
        config=config,
        offset=offset,
        placed=(board_p, right, left, *pieces.values()),
        goal_objects=tuple(names),
        instruction=INSTRUCTION,
        ordered=False,
        misplaced=tuple(wrong),
    )
