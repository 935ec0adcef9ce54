"""Consistent renaming of every object, to show a method never leans on object names.

The method sees only aliases (`object_00`, `object_01`, ...) in the demonstration's states,
the target state and the object lists; the program it writes calls the API with aliases,
and a thin wrapper translates them back before the simulator sees them. Outcomes are
still judged on the real scene.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import Any

from nesycr.errors import UnknownObjectError
from nesycr.symbolic.atoms import Atom, State

NAME_ARGUMENTS = frozenset({"obj_name", "handle_name"})


def alias_map(names: Iterable[str], prefix: str = "object") -> dict[str, str]:
    """Real name -> alias, numbered in sorted order so the map does not depend on scene order."""
    return {name: f"{prefix}_{i:02d}" for i, name in enumerate(sorted(set(names)))}


def rename_state(state: State, mapping: Mapping[str, str]) -> State:
    return frozenset(Atom(a.predicate, tuple(mapping.get(x, x) for x in a.args)) for a in state)


def rename_names(names: Iterable[str], mapping: Mapping[str, str]) -> tuple[str, ...]:
    return tuple(mapping.get(n, n) for n in names)


def renamed_api(
    functions: Mapping[str, Callable[..., Any]], mapping: Mapping[str, str]
) -> dict[str, Callable[..., Any]]:
    """The same functions, speaking aliases: name arguments in, name lists out."""
    back = {alias: real for real, alias in mapping.items()}

    def real(name: object) -> object:
        if isinstance(name, str) and name in back:
            return back[name]
        if isinstance(name, str) and name in mapping:
            raise UnknownObjectError(f"unknown object {name!r}: this scene's objects go by their aliases")
        return name

    def wrap(fn: Callable[..., Any]) -> Callable[..., Any]:
        def call(*args: Any, **kwargs: Any) -> Any:
            args = tuple(real(a) if isinstance(a, str) else a for a in args)
            kwargs = {k: real(v) if k in NAME_ARGUMENTS else v for k, v in kwargs.items()}
            value = fn(*args, **kwargs)
            if isinstance(value, list) and value and all(isinstance(v, str) for v in value):
                return [mapping.get(v, v) for v in value]
            return value

        call.__name__ = getattr(fn, "__name__", "call")
        call.__doc__ = fn.__doc__
        return call

    return {name: wrap(fn) for name, fn in functions.items()}
