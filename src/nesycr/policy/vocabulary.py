"""The names a policy program may use besides its API: the one list the check and the worker share.

Kept deliberately small. Everything here is safe on the values a program can hold
(numbers, strings, lists, dicts, ranges, its own functions and the sandbox's exceptions):
none of these builtins reaches attributes, frames, modules or files, and the methods are
plain container and string operations. `format`/`format_map` are left out because a
format string can walk attributes (`"{0.__class__}"`); `getattr`, `type`, `vars`, `open`,
`eval`, `exec`, `compile`, `globals` and `__import__` are left out for the obvious reasons.

numpy is refused, not wrapped: a whitelist of `np.` functions would still hand out
arrays whose methods and attributes reach far, and converting every result back to
lists changes what `+` means (arrays add, lists concatenate), so the same code would
behave differently inside and outside the sandbox. Policies compute on lists of floats.
"""

from __future__ import annotations

import inspect

from nesycr import errors

SAFE_BUILTINS: frozenset[str] = frozenset(
    {
        "abs", "all", "any", "bool", "dict", "divmod", "enumerate", "filter", "float", "int",
        "isinstance", "len", "list", "map", "max", "min", "pow", "print", "range", "reversed",
        "round", "set", "sorted", "str", "sum", "tuple", "zip",
    }
)  # fmt: skip
"""Builtins bound in the program's namespace (`print` is the sandbox's own: it writes to the parent)."""

SAFE_EXCEPTIONS: tuple[str, ...] = (
    "Exception", "ArithmeticError", "AssertionError", "IndexError", "KeyError", "LookupError",
    "RuntimeError", "TypeError", "ValueError", "ZeroDivisionError",
)  # fmt: skip
"""Builtin exception classes a program may raise and catch."""

API_ERROR = "ApiError"
"""Base class, inside the program, of every error an API call raised in the parent process."""

SAFE_METHODS: frozenset[str] = frozenset(
    {
        # lists
        "append", "extend", "insert", "remove", "pop", "index", "count", "copy", "sort", "reverse", "clear",
        # dicts
        "items", "keys", "values", "get", "update", "setdefault",
        # sets
        "add", "discard", "union", "intersection", "difference",
        # strings
        "lower", "upper", "strip", "lstrip", "rstrip", "startswith", "endswith", "split", "join", "replace",
    }
)  # fmt: skip
"""Method names a program may call (`x.append(...)`); no other attribute access is allowed."""


def project_error_hierarchy() -> tuple[tuple[str, str], ...]:
    """(class name, parent name) of every `NesycrError` class in `nesycr.errors`, parents first.

    The worker rebuilds these as plain classes under `ApiError`, so a program can catch an
    API failure by the name the project gives it (`except EmbodimentError:`) without the
    worker importing the project. Read from the module, not from `__subclasses__()`, so the
    set does not depend on which other modules happen to be imported.
    """
    classes = [
        cls
        for _, cls in inspect.getmembers(errors, inspect.isclass)
        if issubclass(cls, errors.NesycrError) and cls.__module__ == errors.__name__
    ]
    classes.sort(key=lambda cls: (len(cls.__mro__), cls.__name__))
    pairs: list[tuple[str, str]] = []
    for cls in classes:
        parent = API_ERROR if cls is errors.NesycrError else cls.__mro__[1].__name__
        pairs.append((cls.__name__, parent))
    return tuple(pairs)


def exception_names() -> frozenset[str]:
    """Every exception class name bound in a program's namespace."""
    return frozenset(SAFE_EXCEPTIONS) | {API_ERROR} | {name for name, _ in project_error_hierarchy()}


def describe_rules() -> str:
    """The sandbox's language, as comment lines a code writer can put after the API reference.

    Built from the lists above, so what a model is told and what the check enforces
    cannot drift apart. (The methods layer sits below this one; the caller that builds
    the code request appends this text.)
    """
    return (
        "\n".join(
            [
                "# The program runs in a sandbox:",
                "# - Nothing can be imported; numpy and math are not available. Positions, sizes and boxes",
                "#   are lists of floats: compute on their elements, e.g. [p[0], p[1], p[2] + 0.05];",
                "#   d ** 0.5 is a square root.",
                f"# - Builtins: {', '.join(sorted(SAFE_BUILTINS))}.",
                f"# - Methods (the only attribute access): {', '.join(sorted(SAFE_METHODS))}.",
                "# - Format text with f-strings (str.format is not available).",
                "# - No names starting with '_'; no class, lambda, yield, with, global, nonlocal or async.",
                "# - A failed API call raises an error named as in the API (e.g. EmbodimentError, MotionError);",
                f"#   `except {API_ERROR}:` catches any of them.",
            ]
        )
        + "\n"
    )
