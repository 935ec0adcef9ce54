"""Checks of the commands' options that run before any work starts.

A name that names nothing (a method, a reasoner, a grid cell) is refused at once with the
valid ones, so no run starts only to record every episode as the same failure.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import typer

from nesycr.errors import ConfigError
from nesycr.methods.registry import method_names
from nesycr.reasoning.registry import REASONERS
from nesycr.vocabulary import Cell


def check_method(name: str) -> str:
    if name not in method_names():
        raise typer.BadParameter(f"unknown method {name!r}; choose one of: {', '.join(method_names())}")
    return name


OFFLINE_METHODS = ("nesycr", "no_adaptation", "llm_dm")
"""The methods that run with the offline reasoner; the others ask a VLM free-form questions."""


def parse_methods(text: str, reasoner: str) -> tuple[str, ...]:
    """`--method`: one name, a comma-separated list, or `all` (every method; the VLM baselines need --reasoner llm)."""
    if text.strip() == "all":
        if reasoner != "llm":
            raise typer.BadParameter(
                "--method all includes the VLM baselines, which need --reasoner llm; offline, give "
                f"--method {','.join(OFFLINE_METHODS)}"
            )
        return method_names()
    names = tuple(dict.fromkeys(n.strip() for n in text.split(",") if n.strip()))
    if not names:
        raise typer.BadParameter("--method names no method; give one, a comma-separated list, or all")
    return tuple(check_method(n) for n in names)


def check_reasoner(name: str) -> str:
    if name not in REASONERS:
        raise typer.BadParameter(f"unknown reasoner {name!r}; choose one of: {', '.join(REASONERS)}")
    return name


def parse_cell(text: str | None) -> Cell | None:
    """`--category obst_low`: the grid cell of a config file whose name does not give it."""
    if text is None:
        return None
    try:
        return Cell.parse(text)
    except ConfigError as error:
        raise typer.BadParameter(f"--category {error}") from None


MAX_SEED = 2**32 - 1
"""Seeds feed numpy's generators, which take 0 .. 2**32 - 1."""


def check_seed(value: int, option: str) -> int:
    if not 0 <= value <= MAX_SEED:
        raise typer.BadParameter(f"{option} must be a whole number from 0 to {MAX_SEED}, got {value}")
    return value


def check_folder(path: Path, option: str) -> Path:
    """A folder the command will write into: it is created now, so a bad one fails before any work."""
    if path.exists() and not path.is_dir():
        raise typer.BadParameter(f"{option} {path} is a file, not a folder; give a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        why = err.strerror or str(err)
        raise typer.BadParameter(f"{option} {path} cannot be created ({why}); give a writable folder") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise typer.BadParameter(f"{option} {path} is not writable; give a writable folder")
    return path


def check_seconds(value: float, option: str) -> float:
    if not math.isfinite(value) or value <= 0:
        raise typer.BadParameter(f"{option} must be a positive number of seconds, got {value}")
    return value


def parse_ints(text: str, what: str) -> list[int]:
    try:
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise typer.BadParameter(f"{what} is a comma-separated list of integers, got {text!r}") from None


def model_folder(model: str) -> str:
    """A model's run folder: its name with anything but letters, digits, '.', '_' and '-' made '_'."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", model)


def parse_models(text: str) -> list[str]:
    """`--model a,b`: several models, one result each over the same scenarios (Tables 10 and 11)."""
    models = [m.strip() for m in text.split(",") if m.strip()]
    if not models:
        raise typer.BadParameter("--model names no model; give one, or several comma-separated")
    if len(set(models)) != len(models):
        raise typer.BadParameter(f"--model {text!r} names a model twice")
    return models
