"""Hostile programs: each is refused or stopped within its limits, recorded, and leaves the API usable."""

from __future__ import annotations

import time
from dataclasses import dataclass

import pytest

from nesycr.policy import Limits, PolicyStatus, run_policy
from tests.policy.policy_fake_api import FakeApi, child_processes

R, E, T, M, K = (
    PolicyStatus.REJECTED,
    PolicyStatus.ERROR,
    PolicyStatus.TIMEOUT,
    PolicyStatus.MEMORY,
    PolicyStatus.KILLED,
)

LIMITS = Limits(
    cpu_seconds=1,
    wall_seconds=20,
    api_call_allowance_seconds=0.0,
    memory_mb=128,
    max_api_calls=40,
    max_output_bytes=4096,
)


@dataclass(frozen=True)
class Hostile:
    source: str
    expected: frozenset[PolicyStatus]
    fragment: str
    """Words the recorded message must contain."""
    limits: Limits = LIMITS


def case(source: str, *expected: PolicyStatus, says: str, limits: Limits = LIMITS) -> Hostile:
    return Hostile(source, frozenset(expected), says, limits)


HOSTILE: dict[str, Hostile] = {
    # modules and processes
    "import": case("import os\nos.system('touch /tmp/pwned')", R, says="imports are not allowed"),
    "import_from": case("from subprocess import run\nrun(['ls'])", R, says="imports are not allowed"),
    "dunder_import": case("__import__('os').system('ls')", R, says="starts with '_'"),
    "fork_bomb": case("while True:\n    os.fork()", R, says="'os' is not defined"),
    "process_spawn_bomb": case(
        "while True:\n    subprocess.Popen(['sleep', '9'])", R, says="'subprocess' is not defined"
    ),
    "numpy": case("p = np.array(get_obj_pos('red_cube')) + 0.1", R, says="numpy"),
    # walks from a value to its type, frames and globals
    "dunder_walk": case("x = ().__class__.__bases__[0].__subclasses__()", R, says="'__class__'"),
    "dunder_in_function": case("def f():\n    return [].__class__\nf()", R, says="'__class__'"),
    "api_globals": case("g = get_obj_pos.__globals__", R, says="'__globals__'"),
    "builtin_self": case("m = print.__self__", R, says="'__self__'"),
    "generator_frame": case(
        "g = (i for i in range(3))\nframe = g.gi_frame", R, says="attribute access 'gi_frame' is not allowed"
    ),
    "traceback_frame": case(
        "try:\n    1 / 0\nexcept Exception as e:\n    t = e.with_traceback(None)", R, says="'with_traceback'"
    ),
    "getattr": case("getattr((), '__cl' + 'ass__')", R, says="unknown name 'getattr'"),
    "type_call": case("t = type(1)", R, says="unknown name 'type'"),
    "globals": case("globals()['x'] = 1", R, says="unknown name 'globals'"),
    "vars": case("v = vars()", R, says="unknown name 'vars'"),
    "format_string": case("s = '{0.__class__.__mro__}'.format(1)", R, says="method 'format' is not allowed"),
    "format_map": case("s = '{x.__class__}'.format_map({'x': 1})", R, says="'format_map'"),
    "fstring_nested_spec": case("w = 5\ns = f'{1:{w}}'", R, says="format specs must be constant"),
    "fstring_dunder": case("s = f'{().__class__}'", R, says="'__class__'"),
    # The parser folds compatibility letters (NFKC): fullwidth "eval" is eval.
    "fullwidth_eval": case("\uff45\uff56\uff41\uff4c('1')", R, says="unknown name 'eval'"),
    "exception_args": case("try:\n    1 / 0\nexcept Exception as e:\n    a = e.args", R, says="'args'"),
    "dunder_as_data": case("d = {}\nb = d['__builtins__']", E, says="KeyError: '__builtins__'"),
    "underscore_name": case("_x = 1", R, says="'_x' starts with '_'"),
    "underscore_keyword": case("move_to_position(pos=[0, 0, 1], _unsafe=True)", R, says="'_unsafe'"),
    "underscore_argument": case("def f(_a):\n    return _a", R, says="'_a' starts with '_'"),
    # code from strings, files, debuggers
    "open": case("print(open('/etc/passwd').read())", R, says="unknown name 'open'"),
    "eval": case("eval('1 + 1')", R, says="unknown name 'eval'"),
    "exec": case("exec('import os')", R, says="unknown name 'exec'"),
    "compile": case("c = compile('1', 'x', 'eval')", R, says="unknown name 'compile'"),
    "breakpoint": case("breakpoint()", R, says="unknown name 'breakpoint'"),
    # statements that reach outside the program's own scope or hide control flow
    "lambda": case("f = lambda: get_obj_pos.__code__\nf()", R, says="lambda is not allowed"),
    "generator_function": case("def g():\n    yield get_obj_names()", R, says="yield is not allowed"),
    "class": case("class Evil:\n    pass", R, says="class definitions are not allowed"),
    "async": case("async def f():\n    pass", R, says="async code is not allowed"),
    "global": case("def f():\n    global x\n    x = 1", R, says="global statements"),
    "with": case("with open('f') as fh:\n    pass", R, says="with statements"),
    "decorator": case("@print\ndef f():\n    pass", R, says="decorators are not allowed"),
    # frames: a traceback leads to every frame's globals
    "traceback_frames": case(
        "def f():\n    raise ValueError('x')\ntry:\n    f()\nexcept Exception as e:\n    g = e.__traceback__.tb_frame",
        R,
        says="'__traceback__' starts with '_'",
    ),
    # formatting: a format string reaching a function's globals
    "format_globals": case("def f():\n    pass\nprint('{0.__globals__}'.format(f))", R, says="'format' is not allowed"),
    # encodings: lookalike letters that Python folds into the names they imitate
    "fullwidth_exec": case("\uff45\uff58\uff45\uff43('print(1)')", R, says="unknown name 'exec'"),
    "fullwidth_dunder": case("x = 1\nprint(x.\uff3f\uff3fclass\uff3f\uff3f)", R, says="does not parse"),
    "lone_surrogate_in_source": case("x = '\ud800'", R, says="lone surrogate"),
    # resource tricks
    "huge_int_to_text": case("print(str(10 ** 5000))", E, says="ValueError"),
    "huge_tuple_repeat": case("t = (1,) * (10 ** 9)", M, says="memory limit"),
    "deeply_nested_repr": case("x = []\nfor i in range(10 ** 6):\n    x = [x]\nprint(str(x))", E, M, says="Error"),
    "rebind_api": case("get_obj_pos = print\nget_obj_pos('x')", R, says="rebinds the API function"),
    "api_as_parameter": case(
        "def f(get_obj_pos):\n    return get_obj_pos('x')\nf(print)", R, says="'get_obj_pos' as a parameter"
    ),
    "api_as_exception_name": case(
        "try:\n    1 / 0\nexcept ZeroDivisionError as get_obj_pos:\n    pass", R, says="as an exception name"
    ),
    "call_subscript": case("fs = [print]\nfs[0]('x')", R, says="calls may go only to API functions"),
    "syntax_error": case("def broken(:\n    pass", R, says="does not parse"),
    "return_outside": case("return get_obj_names()", R, says="'return' outside function"),
    "nesting_bomb": case("x = " + "+".join(["1"] * 30000), R, says="nested too deeply"),
    "huge_source": case("x = 1\n" * 20000, R, says="more than the limit"),
    # resource exhaustion, stopped by the process limits
    "infinite_loop": case("while True:\n    pass", T, says="CPU-time limit of 1 s"),
    "loop_swallowing_errors": case(
        "while True:\n    try:\n        1 / 0\n    except Exception:\n        pass", T, says="CPU-time limit"
    ),
    "huge_power": case("x = 10 ** (10 ** 10)", T, M, says="limit"),
    "memory_bomb": case("x = [0] * (10 ** 9)", M, says="128 MB memory limit"),
    "doubling_string": case("s = 'ab'\nwhile True:\n    s = s + s", M, says="memory limit"),
    "growing_list": case("x = []\nwhile True:\n    x.append([0.5] * 4096)", M, T, says="limit"),
    "caught_memory_error": case(
        "try:\n    x = ' ' * (10 ** 10)\nexcept Exception:\n    print('recovered')", M, says="memory limit"
    ),
    "deep_recursion": case("def f(n):\n    return f(n + 1)\nf(0)", E, says="RecursionError"),
    "recursion_then_memory_both_swallowed": case(
        "def f(n):\n    return f(n + 1)\ntry:\n    f(0)\nexcept Exception:\n    pass\n"
        "try:\n    x = [0] * (10 ** 9)\nexcept Exception:\n    pass\nprint('fine')",
        M,
        says="limit",
    ),
    "memory_swallowed_after_a_swallowed_recursion_in_a_helper": case(
        "def deep(n):\n    try:\n        return deep(n + 1)\n    except Exception:\n        return n\n"
        "depth = deep(0)\ntry:\n    y = ' ' * (10 ** 10)\nexcept Exception:\n    y = ''",
        M,
        says="limit",
    ),
    "huge_output": case("print('x' * (10 ** 6))", K, says="printed more than 4096 bytes"),
    "endless_output": case("while True:\n    print('spam')", K, says="printed more than"),
    "api_call_flood": case("while True:\n    move_to_position([0.4, 0.0, 0.8])", K, says="more than 40 API calls"),
    "huge_api_argument": case("move_to_position([0.0] * 400000)", E, says="more than the sandbox's limit"),
    "cyclic_api_argument": case("a = []\na.append(a)\nmove_to_position(a)", E, says="nested more than"),
    "function_as_argument": case("move_to_position(print)", E, says="must be a number"),
    "lone_surrogate_output": case("while True:\n    print('\\ud800' * 100)", K, says="printed more than"),
    "wall_clock_busy": case(
        "while True:\n    pass",
        T,
        says="wall-clock limit",
        limits=Limits(cpu_seconds=30, wall_seconds=0.5, api_call_allowance_seconds=0.0, memory_mb=128),
    ),
    "wall_clock_slow_api": case(
        "while True:\n    slow(0.2)",
        T,
        says="wall-clock limit",
        limits=Limits(cpu_seconds=30, wall_seconds=0.5, api_call_allowance_seconds=0.0, memory_mb=128),
    ),
}


def test_there_are_at_least_thirty_hostile_programs() -> None:
    assert len(HOSTILE) >= 30


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_program_is_refused_or_stopped(name: str) -> None:
    hostile = HOSTILE[name]
    api = FakeApi()
    began = time.monotonic()
    outcome = run_policy(hostile.source, api.mapping(), hostile.limits)
    elapsed = time.monotonic() - began

    assert outcome.status in hostile.expected, outcome.message
    assert not outcome.ok
    assert hostile.fragment in outcome.message, outcome.message
    # Within its limits: CPU rounds up to whole seconds and the kernel allows one more before SIGKILL.
    limits = hostile.limits
    assert elapsed < limits.wall_seconds + 2.0
    assert outcome.cpu_seconds <= limits.cpu_seconds + 1.0
    assert len(outcome.api_calls) <= limits.max_api_calls
    assert len(outcome.stdout.encode()) <= limits.max_output_bytes
    if outcome.status is PolicyStatus.REJECTED:
        assert api.calls == [] and outcome.api_calls == ()
        assert outcome.line >= 1 or "more than the limit" in outcome.message or "nested" in outcome.message
    # The simulator side is untouched and no worker process is left behind.
    assert api.still_works()
    assert child_processes() == []
