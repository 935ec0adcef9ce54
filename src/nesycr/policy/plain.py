"""The plain data that may cross the sandbox boundary, checked on the parent's side.

Only None, bools, ints, floats, strings and (nested) lists of them cross, in either
direction: they carry every perception result and every action argument the API has
(positions, boxes, sizes, names, flags), and nothing that holds a reference back into
either process. The worker checks the program's arguments too; the parent checks
again because it does not trust the worker, and checks the API's return values
because an API that returns anything else has broken its contract.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nesycr.errors import SandboxError
from nesycr.policy.outcome import PlainValue

MAX_DEPTH = 16


class NotPlainData(SandboxError):
    """The worker sent a value that is not plain data (the worker's own check should have stopped it)."""


def from_worker(value: Any, where: str, depth: int = 0) -> Any:
    """A decoded JSON value from the worker, checked to be plain data (lists stay lists)."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, list):
        if depth >= MAX_DEPTH:
            raise NotPlainData(f"{where} is nested more than {MAX_DEPTH} lists deep")
        return [from_worker(v, where, depth + 1) for v in value]
    raise NotPlainData(f"{where} is a {type(value).__name__}, not plain data")


def to_worker(value: object, where: str, depth: int = 0) -> Any:
    """An API value as plain data: numpy arrays and scalars and tuples become lists and numbers.

    Anything else raises `SandboxError`: the API broke its contract, which is a bug to fix,
    not a failure of the program to record.
    """
    if isinstance(value, np.ndarray):
        return to_worker(value.tolist(), where, depth)
    if isinstance(value, np.generic):
        return to_worker(value.item(), where, depth)
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return float(value)
    if isinstance(value, list | tuple):
        if depth >= MAX_DEPTH:
            raise SandboxError(f"{where} is nested more than {MAX_DEPTH} lists deep")
        return [to_worker(v, where, depth + 1) for v in value]
    raise SandboxError(
        f"{where} is a {type(value).__name__}; the sandbox passes only None, bool, int, float, str "
        "and lists of them: convert it in the API function"
    )


def freeze(value: Any) -> PlainValue:
    """Plain data with lists turned into tuples, for hashable call records."""
    if isinstance(value, list):
        return tuple(freeze(v) for v in value)
    result: PlainValue = value
    return result
