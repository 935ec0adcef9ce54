"""The static check a policy program passes before it runs.

The check works on the syntax tree and is written as a whitelist: every node type a
robot policy needs (assignments, arithmetic, comparisons, indexing, loops, `if`,
`try`, its own functions) is listed, and anything else is refused with its line,
column and code. The rules that make it safe, rather than merely tidy:

* no name, attribute, argument or keyword that starts with `_` (the door to dunders);
* no attribute access except calling a method from `SAFE_METHODS` on a value, so no
  path leads from a value to its type, its frame, its globals or a module;
* no imports, `global`/`nonlocal`, classes, `lambda`, `yield`, `async`, `with`;
* names come from the API, `SAFE_BUILTINS`, the sandbox's exception classes, or the
  program's own bindings; calls go to the API, those builtins and classes, or the
  program's own functions;
* f-strings may carry only constant format specs (`{x:.3f}`), and `str.format` is not a
  method the program may call, so no format string reaches an attribute.

The worker runs the program with exactly these builtins, so the check and the run
agree; the process limits catch what a static check cannot (loops, memory, recursion).
"""

from __future__ import annotations

import ast
from collections.abc import Collection, Iterable
from dataclasses import dataclass

from nesycr.errors import PolicyRejected, SandboxError
from nesycr.policy.vocabulary import SAFE_BUILTINS, SAFE_METHODS, exception_names

MAX_SOURCE_CHARS = 100_000
"""Longer programs are refused before parsing: a policy is a page of code, not a data file."""

_STATEMENTS: tuple[type[ast.AST], ...] = (
    ast.Module, ast.FunctionDef, ast.Return, ast.Delete, ast.Assign, ast.AugAssign, ast.For, ast.While,
    ast.If, ast.Try, ast.Raise, ast.Assert, ast.Expr, ast.Pass, ast.Break, ast.Continue,
)  # fmt: skip
_EXPRESSIONS: tuple[type[ast.AST], ...] = (
    ast.BoolOp, ast.NamedExpr, ast.BinOp, ast.UnaryOp, ast.IfExp, ast.Dict, ast.Set, ast.ListComp,
    ast.SetComp, ast.DictComp, ast.GeneratorExp, ast.Compare, ast.Call, ast.FormattedValue, ast.JoinedStr,
    ast.Constant, ast.Attribute, ast.Subscript, ast.Starred, ast.Name, ast.List, ast.Tuple, ast.Slice,
)  # fmt: skip
_PARTS: tuple[type[ast.AST], ...] = (
    ast.expr_context, ast.boolop, ast.operator, ast.unaryop, ast.cmpop, ast.comprehension,
    ast.ExceptHandler, ast.arguments, ast.arg, ast.keyword,
)  # fmt: skip
_ALLOWED = _STATEMENTS + _EXPRESSIONS + _PARTS

_REFUSED_WHY: dict[type[ast.AST], str] = {
    ast.Import: "imports are not allowed: the API functions are already defined",
    ast.ImportFrom: "imports are not allowed: the API functions are already defined",
    ast.Global: "global statements are not allowed: pass values as arguments and return them",
    ast.Nonlocal: "nonlocal statements are not allowed: pass values as arguments and return them",
    ast.ClassDef: "class definitions are not allowed: use functions, lists and dicts",
    ast.Lambda: "lambda is not allowed: define a named function with def",
    ast.Yield: "yield is not allowed: return a list instead",
    ast.YieldFrom: "yield is not allowed: return a list instead",
    ast.Await: "async code is not allowed",
    ast.AsyncFunctionDef: "async code is not allowed",
    ast.AsyncFor: "async code is not allowed",
    ast.AsyncWith: "async code is not allowed",
    ast.With: "with statements are not allowed",
    ast.AnnAssign: "annotated assignments are not allowed: write a plain assignment",
}

_MISSING_MODULE_HINT = (
    "no modules are available to policies (numpy, math and the rest are refused): positions, sizes and "
    "boxes are lists of floats, so compute on their elements with + - * / ** (for example "
    "[p[0], p[1], p[2] + 0.05], or d ** 0.5 for a square root)"
)
_MODULE_NAMES = frozenset({"np", "numpy", "math", "os", "sys", "time", "random", "subprocess", "builtins"})


@dataclass(frozen=True)
class CheckedProgram:
    """A program that passed the static check, with what the check learned about it."""

    source: str
    api_names: frozenset[str]
    """The API functions it may call (the check's `allowed_calls`)."""
    called_api: frozenset[str]
    """The API functions its text calls."""
    functions: frozenset[str]
    """The functions it defines itself."""


def check_program(source: str, allowed_calls: Collection[str], *, max_chars: int = MAX_SOURCE_CHARS) -> CheckedProgram:
    """Check a policy program's syntax tree; raise `PolicyRejected` at the first rule it breaks."""
    api = _validated_api(allowed_calls)
    if len(source) > max_chars:
        raise PolicyRejected(f"the program has {len(source)} characters, more than the limit of {max_chars}")
    tree = _parse(source)
    checked = _Checker(source, api).run(tree)
    _compile(tree)
    return checked


def _validated_api(allowed_calls: Collection[str]) -> frozenset[str]:
    api = frozenset(allowed_calls)
    reserved = SAFE_BUILTINS | exception_names()
    for name in sorted(api):
        if not name.isidentifier() or name.startswith("_"):
            raise SandboxError(f"API name {name!r} must be an identifier that does not start with '_'")
        if name in reserved:
            raise SandboxError(f"API name {name!r} collides with a sandbox builtin: rename the API function")
    return api


def _parse(source: str) -> ast.Module:
    try:
        return ast.parse(source, filename="<policy>", mode="exec")
    except SyntaxError as error:
        raise PolicyRejected(
            f"the program does not parse: {error.msg}",
            line=error.lineno or 0,
            column=(error.offset or 0),
            code=(error.text or "").strip(),
        ) from None
    except UnicodeError:
        at = next((i for i, c in enumerate(source) if "\ud800" <= c <= "\udfff"), 0)
        line = source.count("\n", 0, at) + 1
        raise PolicyRejected(
            "the program holds a character that is not text (a lone surrogate, U+D800-U+DFFF); write it as an "
            "escape such as '\\ud800' inside a string literal",
            line=line,
            column=at - (source.rfind("\n", 0, at) + 1) + 1,
        ) from None
    except (RecursionError, MemoryError):
        # CPython's parser reports an overflowing nesting stack as one of these two.
        raise PolicyRejected("the program is nested too deeply to parse: split long expressions") from None


def _compile(tree: ast.Module) -> None:
    """Compile without running, to find what the parser lets through (`return` outside a function)."""
    try:
        compile(tree, "<policy>", "exec")
    except SyntaxError as error:
        raise PolicyRejected(
            f"the program does not compile: {error.msg}",
            line=error.lineno or 0,
            column=error.offset or 0,
            code=(error.text or "").strip(),
        ) from None
    except (RecursionError, MemoryError):
        raise PolicyRejected("the program is nested too deeply to compile: split long expressions") from None


def _in_source_order(tree: ast.Module) -> list[tuple[ast.AST, tuple[int, int]]]:
    """Every node with its (line, column offset), by position and, at one position, innermost first.

    So a refusal names the first offence a reader meets, and the most specific one:
    `open(...).read()` is refused for `open`, not for `.read`. Nodes without a position
    (operators, `with` items) take their parent's. Iterative, so deep trees cannot
    overflow the stack.
    """
    keyed: list[tuple[tuple[int, int, int], int, ast.AST]] = []
    stack: list[tuple[ast.AST, int, tuple[int, int]]] = [(tree, 0, (0, 0))]
    while stack:
        node, depth, inherited = stack.pop()
        where = (getattr(node, "lineno", inherited[0]), getattr(node, "col_offset", inherited[1]))
        keyed.append(((where[0], where[1], -depth), len(keyed), node))
        stack.extend((child, depth + 1, where) for child in ast.iter_child_nodes(node))
    keyed.sort(key=lambda item: item[:2])
    return [(node, key[:2]) for key, _, node in keyed]


class _Checker:
    """One pass over one tree; holds what the rules need to know about the whole program."""

    def __init__(self, source: str, api: frozenset[str]) -> None:
        self.source = source
        self.api = api
        self.exceptions = exception_names()
        self.positions: dict[int, tuple[int, int]] = {}

    def run(self, tree: ast.Module) -> CheckedProgram:
        ordered = _in_source_order(tree)
        self.positions = {id(node): where for node, where in ordered}
        nodes = [node for node, _ in ordered]
        # Constructs refused outright are named first, before the parts they contain.
        for node in nodes:
            if type(node) in _REFUSED_WHY:
                self._refuse(node, _REFUSED_WHY[type(node)])
        functions = {node.name for node in nodes if isinstance(node, ast.FunctionDef)}
        bound = set(functions) | set(self._bound_names(nodes))
        callees = {id(node.func) for node in nodes if isinstance(node, ast.Call)}
        known = self.api | SAFE_BUILTINS | self.exceptions | bound
        callable_names = self.api | SAFE_BUILTINS | self.exceptions | functions
        for node in nodes:
            self._check_node(node, known=known, callable_names=callable_names, callees=callees)
        called = {
            node.func.id
            for node in nodes
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in self.api
        }
        return CheckedProgram(self.source, self.api, frozenset(called), frozenset(functions))

    def _bound_names(self, nodes: Iterable[ast.AST]) -> Iterable[str]:
        for node in nodes:
            if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store | ast.Del):
                yield node.id
            elif isinstance(node, ast.arg):
                yield node.arg
            elif isinstance(node, ast.ExceptHandler) and node.name:
                yield node.name

    def _check_node(
        self,
        node: ast.AST,
        *,
        known: set[str] | frozenset[str],
        callable_names: frozenset[str],
        callees: set[int],
    ) -> None:
        if not isinstance(node, _ALLOWED):
            self._refuse(node, f"{type(node).__name__} is not allowed in a policy program")
        if isinstance(node, ast.Name):
            self._check_name(node, known)
        elif isinstance(node, ast.Attribute):
            self._check_attribute(node, callees, known)
        elif isinstance(node, ast.Call):
            self._check_call(node, callable_names, known)
        elif isinstance(node, ast.FunctionDef):
            self._check_function(node)
        elif isinstance(node, ast.arg):
            self._check_identifier(node, node.arg, "argument")
            self._check_not_api(node, node.arg, "a parameter")
            if node.annotation is not None:
                self._refuse(node, "annotations are not allowed")
        elif isinstance(node, ast.keyword) and node.arg is not None:
            self._check_identifier(node, node.arg, "keyword argument")
        elif isinstance(node, ast.ExceptHandler) and node.name:
            self._check_identifier(node, node.name, "exception name")
            self._check_not_api(node, node.name, "an exception name")
        elif isinstance(node, ast.FormattedValue):
            self._check_format_spec(node)

    def _check_name(self, node: ast.Name, known: set[str] | frozenset[str]) -> None:
        self._check_identifier(node, node.id, "name")
        if isinstance(node.ctx, ast.Store | ast.Del) and node.id in self.api:
            self._refuse(node, f"the program rebinds the API function {node.id!r}: choose another name")
        if isinstance(node.ctx, ast.Load) and node.id not in known:
            if node.id in _MODULE_NAMES:
                self._refuse(node, f"{node.id!r} is not defined: {_MISSING_MODULE_HINT}")
            self._refuse(
                node,
                f"unknown name {node.id!r}: use API functions, the safe builtins "
                f"({', '.join(sorted(SAFE_BUILTINS))}) or names the program assigns",
            )

    def _check_attribute(self, node: ast.Attribute, callees: set[int], known: set[str] | frozenset[str]) -> None:
        if isinstance(node.value, ast.Name):
            self._check_name(node.value, known)  # so `np.array` is refused as np, with the hint
        self._check_identifier(node, node.attr, "attribute")
        if id(node) not in callees or not isinstance(node.ctx, ast.Load):
            self._refuse(node, f"attribute access {node.attr!r} is not allowed: only method calls such as x.append(v)")
        if node.attr not in SAFE_METHODS:
            self._refuse(
                node,
                f"method {node.attr!r} is not allowed; allowed methods: {', '.join(sorted(SAFE_METHODS))}",
            )

    def _check_call(self, node: ast.Call, callable_names: frozenset[str], known: set[str] | frozenset[str]) -> None:
        func = node.func
        if isinstance(func, ast.Attribute):
            return  # checked as an attribute: only a whitelisted method
        if isinstance(func, ast.Name):
            self._check_name(func, known)  # an unknown name says so, rather than "not callable"
        if not isinstance(func, ast.Name) or func.id not in callable_names:
            self._refuse(
                node,
                "calls may go only to API functions, safe builtins, exception classes "
                "or functions the program defines with def",
            )

    def _check_function(self, node: ast.FunctionDef) -> None:
        self._check_identifier(node, node.name, "function name")
        if node.name in self.api:
            self._refuse(node, f"the program redefines the API function {node.name!r}: choose another name")
        if node.decorator_list:
            self._refuse(node.decorator_list[0], "decorators are not allowed")
        if node.returns is not None:
            self._refuse(node.returns, "annotations are not allowed")

    def _check_not_api(self, node: ast.AST, name: str, what: str) -> None:
        """A parameter or an `except ... as` name that is an API function would hide it in its scope."""
        if name in self.api:
            self._refuse(node, f"the program rebinds the API function {name!r} as {what}: choose another name")

    def _check_format_spec(self, node: ast.FormattedValue) -> None:
        spec = node.format_spec
        if spec is None:
            return
        if not (isinstance(spec, ast.JoinedStr) and all(isinstance(v, ast.Constant) for v in spec.values)):
            self._refuse(node, "f-string format specs must be constant, such as {x:.3f}")

    def _check_identifier(self, node: ast.AST, name: str, what: str) -> None:
        if name.startswith("_"):
            self._refuse(node, f"{what} {name!r} starts with '_': such names are not allowed")

    def _refuse(self, node: ast.AST, message: str) -> None:
        line, offset = self.positions.get(id(node), (0, -1))
        column = offset + 1
        raise PolicyRejected(message, line=line, column=column, code=self._code(node))

    def _code(self, node: ast.AST) -> str:
        segment = ast.get_source_segment(self.source, node) if hasattr(node, "lineno") else None
        if segment is None:
            return ""
        first = segment.splitlines()[0] if segment else ""
        return first if len(first) <= 120 else first[:117] + "..."
