"""The physics package's layout: imports run one way, the reference solvers stay out of the fast path.

* the fast path (``params``, ``modes``, ``modal_step``, ``blas_threads``, ``table``, ``stacked``)
  imports neither the exact solver (``model``) at module level nor the reference solvers
  (``reference/``);
* nothing in ``beam_env.physics`` imports the environments or gymnasium, and the module-level imports
  between its modules form no cycle;
* ``import beam_env``, ``import beam_env.physics`` and the environments load no reference solver;
* the old module paths (``beam_env.physics.fem``, ``.laplace``, ``.fem_replay``,
  ``beam_env.physics.model.PhysicsOptions``) still give the same objects.
"""

from __future__ import annotations

import ast
import graphlib
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

import beam_env.physics

PHYSICS = Path(beam_env.physics.__file__).resolve().parent
FAST_PATH = ("params", "modes", "modal_step", "blas_threads", "table", "stacked")
SHIMS = {"fem": "reference.fem", "laplace": "reference.laplace", "fem_replay": "reference.fem_replay"}


def _module_name(path: Path) -> str:
    rel = path.relative_to(PHYSICS).with_suffix("")
    parts = [p for p in rel.parts if p != "__init__"]
    return ".".join(parts)  # "" for the package itself


def _imports(path: Path, module_level_only: bool) -> set[str]:
    """What ``path`` imports: ``"physics:<module>"`` inside beam_env.physics, absolute names outside.

    ``from .x import y`` counts as ``x.y`` where that is a module, else as ``x``.
    """
    tree = ast.parse(path.read_text())
    name = _module_name(path)
    package = [p for p in name.split(".") if p]
    if path.name != "__init__.py":
        package = package[:-1]
    modules = set(_physics_modules())
    nodes = tree.body if module_level_only else list(ast.walk(tree))
    found: set[str] = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
            continue
        if not isinstance(node, ast.ImportFrom):
            continue
        if node.level == 0:
            base = node.module or ""
            if base != "beam_env.physics" and not base.startswith("beam_env.physics."):
                found.add(base)
                continue
            base = base.removeprefix("beam_env.physics").lstrip(".")
        else:
            up = package[: len(package) - (node.level - 1)]
            base = ".".join([*up, *(node.module.split(".") if node.module else [])])
        for alias in node.names:
            sub = ".".join(filter(None, [base, alias.name]))
            found.add("physics:" + (sub if sub in modules else base))
    return found


def _physics_modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PHYSICS.rglob("*.py"))}


def _internal(imports: set[str], modules: dict[str, Path]) -> set[str]:
    """The physics modules among ``imports`` (a name imported from a module counts as the module)."""
    return {i.removeprefix("physics:") for i in imports if i.startswith("physics:")} & set(modules)


def test_the_fast_path_imports_neither_the_exact_solver_nor_the_reference_solvers() -> None:
    modules = _physics_modules()
    for name in FAST_PATH:
        top = _internal(_imports(modules[name], module_level_only=True), modules)
        assert "model" not in top, f"{name}.py imports model.py at module level"
        every = _internal(_imports(modules[name], module_level_only=False), modules)
        assert not {m for m in every if m.startswith("reference") or m in SHIMS}, name


def test_physics_imports_no_environment_and_no_gymnasium() -> None:
    for name, path in _physics_modules().items():
        for imported in _imports(path, module_level_only=False):
            assert not imported.startswith(("gymnasium", "beam_env.envs", "agents")), (
                name,
                imported,
            )
            assert imported != "beam_env", (name, imported)


def test_the_module_level_imports_have_no_cycle() -> None:
    modules = _physics_modules()
    graph = {
        name: _internal(_imports(path, module_level_only=True), modules) for name, path in modules.items()
    }
    try:  # the standard library's topological sort names a cycle if there is one
        tuple(graphlib.TopologicalSorter(graph).static_order())
    except graphlib.CycleError as exc:
        pytest.fail("import cycle: " + " -> ".join(exc.args[1]))


def test_reference_solvers_are_imported_only_by_their_old_paths() -> None:
    modules = _physics_modules()
    for name, path in modules.items():
        if name.startswith("reference") or name in SHIMS:
            continue
        every = _internal(_imports(path, module_level_only=False), modules)
        assert not {m for m in every if m.startswith("reference") or m in SHIMS}, name


def test_importing_the_package_and_the_environments_loads_no_reference_solver() -> None:
    code = (
        "import sys, beam_env, beam_env.physics, beam_env.envs\n"
        "bad = sorted(m for m in sys.modules if m.startswith('beam_env.physics.reference')"
        " or m in ('beam_env.physics.fem', 'beam_env.physics.laplace', 'beam_env.physics.fem_replay')"
        " or m == 'mpmath')\n"
        "print(bad)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr


@pytest.mark.parametrize("old, new", sorted(SHIMS.items()))
def test_the_old_module_paths_warn_and_resolve_to_the_reference_solvers(old: str, new: str) -> None:
    shim = importlib.import_module(f"beam_env.physics.{old}")
    impl = importlib.import_module(f"beam_env.physics.{new}")
    assert shim.__all__ == impl.__all__
    for name in impl.__all__:
        with pytest.warns(DeprecationWarning, match=f"0.3.0; import it from beam_env.physics.{new}"):
            assert getattr(shim, name) is getattr(impl, name), name
    assert f"beam_env.physics.{new}" in (shim.__doc__ or ""), "the shim's docstring names the new home"


def test_physics_options_lives_with_the_parameters_and_keeps_its_old_paths() -> None:
    from beam_env.physics import PhysicsOptions, model, params, table

    assert PhysicsOptions is params.PhysicsOptions is model.PhysicsOptions is table.PhysicsOptions
    assert PhysicsOptions.__module__ == "beam_env.physics.params"


def test_the_stacked_stepper_keeps_its_old_path() -> None:
    from beam_env.physics import stacked, table

    with pytest.warns(DeprecationWarning, match="0.3.0; import it from beam_env.physics.stacked"):
        assert table.StackedStepper is stacked.StackedStepper
    assert "StackedStepper" in dir(table)
