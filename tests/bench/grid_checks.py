"""What every generated grid file must hold, whichever generator wrote it."""

from __future__ import annotations

from nesycr.embodiment import Embodiment
from nesycr.env.config import ConfigFile, EpisodeConfig


def pairs(episode: EpisodeConfig) -> list[tuple[int, int]]:
    """(source, target) obst_level of each subtask."""
    return [(s.obst_level, t.obst_level) for s, t in zip(episode.source_subtasks, episode.target_subtasks, strict=True)]


def assert_file_structure(f: ConfigFile, *, comb_one_sided: bool) -> None:
    """Densities, shared subtasks and variants, and the change each axis makes.

    `comb_one_sided`: every comb subtask keeps obstacles on one side only (the paper grid).
    """
    n, multi = {"low": (2, 0), "medium": (3, 1), "high": (4, 2)}[f.cell.density]
    for ep in f.episodes:
        src, tgt = ep.source_subtasks, ep.target_subtasks
        assert len(src) == n and all(s.multi_level == multi for s in src + tgt)
        assert [(s.task, s.variant) for s in src] == [(t.task, t.variant) for t in tgt]
        p = pairs(ep)
        if f.cell.axis == "obst":
            assert all(s == 0 for s, _ in p) and any(t > 0 for _, t in p)
        elif f.cell.axis == "affo":
            assert all(t == 0 for _, t in p) and any(s > 0 for s, _ in p)
        elif f.cell.axis in ("grip", "vacu"):
            assert p == [(0, 0)] * n
            assert ep.ee_type is (Embodiment.GRIPPER if f.cell.axis == "grip" else Embodiment.SUCTION)
        else:
            assert not comb_one_sided or all(s == 0 or t == 0 for s, t in p)
            assert ep.ee_type is not None or any(s != t for s, t in p)
