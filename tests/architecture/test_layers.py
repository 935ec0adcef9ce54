"""The dependency graph is the one the README's layer table states, and nothing more.

`symbolic` and `policy` are leaves; `reasoning` never sees the simulator; `methods` sees only
the API's description of it. The top-level modules every layer shares import only each other.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "nesycr"
SHARED = frozenset({"nesycr.errors", "nesycr.embodiment", "nesycr.vocabulary"})
LAYERS = ("symbolic", "env", "reasoning", "methods", "policy", "bench", "cli")
MAY_IMPORT: dict[str, frozenset[str]] = {
    "symbolic": frozenset(),
    "policy": frozenset(),
    "env": frozenset({"symbolic"}),
    "reasoning": frozenset({"symbolic"}),
    "methods": frozenset({"symbolic", "reasoning"}),
    "bench": frozenset({"symbolic", "env", "reasoning", "methods", "policy"}),
    "cli": frozenset({"symbolic", "env", "reasoning", "methods", "policy", "bench"}),
}
MODULES_ALSO: dict[str, frozenset[str]] = {
    # Code synthesis shows the model the API's description; it never touches the simulator.
    "methods": frozenset({"nesycr.env.api_spec"}),
}


def modules_imported(path: Path) -> set[str]:
    """Every module a file imports; `from nesycr import x` counts as `nesycr.x`."""
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level > 0:
            names.add("<relative import>")
        elif isinstance(node, ast.ImportFrom) and node.module == "nesycr":
            names.update(f"nesycr.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def imports_of(path: Path) -> set[str]:
    return {n for n in modules_imported(path) if n.startswith("nesycr.") or n in ("nesycr", "<relative import>")}


def breaches(layer: str) -> list[str]:
    bad: list[str] = []
    for path in sorted((SRC / layer).rglob("*.py")):
        for name in sorted(imports_of(path)):
            if name in SHARED or name in MODULES_ALSO.get(layer, frozenset()):
                continue
            target = name.split(".")[1] if name.startswith("nesycr.") else name
            if target != layer and target not in MAY_IMPORT[layer]:
                bad.append(f"{path.relative_to(SRC)} imports {name}")
    return bad


@pytest.mark.parametrize("layer", LAYERS)
def test_layer_imports_only_what_the_table_allows(layer: str) -> None:
    assert not breaches(layer), "\n".join(breaches(layer))


def test_shared_modules_import_only_each_other() -> None:
    for name in SHARED:
        path = SRC / f"{name.split('.')[1]}.py"
        assert imports_of(path) <= SHARED, f"{path.name} imports {imports_of(path) - SHARED}"


def test_every_package_is_a_layer_or_a_shared_module() -> None:
    packages = {p.name for p in SRC.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    modules = {f"nesycr.{p.stem}" for p in SRC.glob("*.py") if p.stem != "__init__"}
    assert packages == set(LAYERS)
    assert modules == SHARED


def test_the_check_catches_an_upward_import(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    fake = tmp_path / "nesycr"
    (fake / "reasoning").mkdir(parents=True)
    (fake / "reasoning" / "peek.py").write_text("from nesycr.env.mujoco.world import World\n")
    monkeypatch.setattr(f"{__name__}.SRC", fake)
    assert breaches("reasoning") == ["reasoning/peek.py imports nesycr.env.mujoco.world"]


BACKEND = SRC / "env" / "mujoco"
BACKEND_CHOOSER = SRC / "env" / "scenario.py"


def simulator_imports(path: Path) -> set[str]:
    names = modules_imported(path)
    return {n for n in names if n.split(".")[0] == "mujoco" or n.startswith("nesycr.env.mujoco")}


def test_the_benchmark_side_of_env_never_sees_the_simulator() -> None:
    """Configs, tasks, rules, observer, API, expert and demonstrations are simulator-free;
    `env/scenario.py` alone picks the backend."""
    bad = [
        f"{path.relative_to(SRC)} imports {sorted(simulator_imports(path))}"
        for path in sorted((SRC / "env").rglob("*.py"))
        if BACKEND not in path.parents and path != BACKEND_CHOOSER and simulator_imports(path)
    ]
    assert not bad, "\n".join(bad)
