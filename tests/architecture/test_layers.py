"""Layers import only downward (DESIGN.md): a newcomer can trust the layer table."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "nesycr"
ORDER = ("symbolic", "env", "reasoning", "methods", "policy", "bench", "cli")
SHARED = {"nesycr.errors", "nesycr.embodiment", "nesycr"}
ALLOWED_EXTRA = {
    # Code synthesis shows the model the API's description; it never touches the simulator.
    "methods": {"nesycr.env.api_spec"},
    # The offline code writer reads the same description of the API.
    "reasoning": {"nesycr.env.api_spec"},
}
FORBIDDEN = {
    "env": {"reasoning", "methods", "policy", "bench", "cli"},
    "reasoning": {"methods", "policy", "bench", "cli", "env"},
    "methods": {"policy", "bench", "cli", "env"},
    "policy": {"methods", "reasoning", "bench", "cli", "env"},
    "symbolic": set(ORDER) - {"symbolic"},
}


def imports_of(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return {n for n in names if n == "nesycr" or n.startswith("nesycr.")}


@pytest.mark.parametrize("layer", ORDER)
def test_layer_imports_only_downward(layer: str) -> None:
    bad: list[str] = []
    for path in sorted((SRC / layer).rglob("*.py")):
        for name in imports_of(path):
            if name in SHARED or name in ALLOWED_EXTRA.get(layer, set()):
                continue
            target = name.split(".")[1]
            if target in FORBIDDEN.get(layer, set()):
                bad.append(f"{path.relative_to(SRC)} imports {name}")
    assert not bad, "\n".join(bad)
