"""The API described as data matches the real methods, and the reference text per robot."""

from __future__ import annotations

import ast
import inspect

import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.api import PrimitiveAPI
from nesycr.env.api_spec import PRIMITIVE_NAMES, PRIMITIVES, api_reference, primitive, primitives_for
from nesycr.env.mujoco.world import World
from tests.env.robot_test_scene import build_tiny_scene


def _documented(signature: str) -> list[tuple[str, object]]:
    tree = ast.parse(f"def f{signature}: pass")
    function = tree.body[0]
    assert isinstance(function, ast.FunctionDef)
    args = function.args.args
    defaults = [ast.literal_eval(d) for d in function.args.defaults]
    padded = [inspect.Parameter.empty] * (len(args) - len(defaults)) + defaults
    return [(a.arg, d) for a, d in zip(args, padded, strict=True)]


@pytest.mark.parametrize("spec", PRIMITIVES, ids=lambda p: p.name)
def test_documented_signature_is_the_real_one(spec) -> None:  # type: ignore[no-untyped-def]
    real = inspect.signature(getattr(PrimitiveAPI, spec.name))
    params = [(n, p.default) for n, p in real.parameters.items() if n != "self"]
    assert params == _documented(spec.signature)
    assert all(p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD for n, p in real.parameters.items())


def test_the_paper_tables_are_all_there() -> None:
    assert len(PRIMITIVES) == 19 and len(set(PRIMITIVE_NAMES)) == 19
    assert {p.name for p in primitives_for(Embodiment.GRIPPER)} >= {"close_gripper", "grasp_handle"}
    assert not {p.name for p in primitives_for(Embodiment.GRIPPER)} & {"activate_vacuum", "detach_vacuum_handle"}
    assert len(primitives_for(Embodiment.SUCTION)) == 15 == len(primitives_for(Embodiment.GRIPPER))
    with pytest.raises(KeyError, match="not a primitive"):
        primitive("pick")


@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_functions_are_exactly_the_documented_set(embodiment: Embodiment) -> None:
    api = PrimitiveAPI(World(build_tiny_scene(embodiment)))
    assert list(api.functions()) == [p.name for p in primitives_for(embodiment)]


@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_reference_text_names_only_this_robots_primitives(embodiment: Embodiment) -> None:
    text = api_reference(embodiment)
    for p in PRIMITIVES:
        assert (f"def {p.name}(" in text) == p.available_on(embodiment)
    assert "move_gripper_to(obj_name: str, depth: float = 0.01, pointing_to: str = 'down')" in text
    assert "import mujoco" not in text


def test_api_spec_does_not_import_mujoco() -> None:
    import nesycr.env.api_spec as module

    source = inspect.getsource(module)
    assert "import mujoco" not in source and "nesycr.env.mujoco.world" not in source
