"""The layout of beam_env.envs: imports run one way, and the old import paths still work."""

from __future__ import annotations

import ast
import graphlib
from pathlib import Path

import pytest

import beam_env

PACKAGE = Path(beam_env.__file__).parent


def _imports(path: Path) -> set[str]:
    """The absolute names of the modules a file imports (relative imports resolved, type-only ones too)."""
    package = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts[:-1])
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                out.add(f"{base}.{node.module}" if node.module else base)
            else:
                out.add(node.module or "")
    return out


def test_envs_modules_import_one_way():
    modules = {f"beam_env.envs.{p.stem}": _imports(p) for p in (PACKAGE / "envs").glob("*.py")}
    graph = {m: {i for i in imps if i in modules and i != m} for m, imps in modules.items()}
    graph["beam_env.envs.__init__"] = set()  # the package's own listing imports everything
    try:  # the standard library's topological sort names a cycle if there is one
        tuple(graphlib.TopologicalSorter(graph).static_order())
    except graphlib.CycleError as exc:
        raise AssertionError(f"import cycle: {' -> '.join(exc.args[1])}") from None
    for m, imps in modules.items():
        assert not any(i == "agents" or i.startswith("agents.") for i in imps), m
    # the renderer is given what it draws: it needs neither the env nor its module
    assert "beam_env.envs.base" not in modules["beam_env.envs.rendering"]
    assert "beam_env.envs.base" not in modules["beam_env.envs.engine"]
    assert "beam_env.envs.engine" not in modules["beam_env.envs.config"]


def test_physics_does_not_import_envs():
    for path in (PACKAGE / "physics").rglob("*.py"):
        assert not any(i.startswith("beam_env.envs") for i in _imports(path)), path


def test_the_old_import_paths_warn_and_still_work():
    from beam_env.envs import base, config, loads, plants, rendering

    homes = {"OBJECTIVES": config, "OBS_BOUND": config, "OBS_NAMES": config, "CHUNK_STEPS": loads}
    homes |= {"build_table": plants, "headless": rendering}
    for name, home in homes.items():
        with pytest.warns(DeprecationWarning, match=f"0.3.0; import it from {home.__name__}"):
            assert getattr(base, name) is getattr(home, name)
        assert name not in base.__all__
    with pytest.raises(AttributeError, match="no attribute 'nothing_here'"):
        base.nothing_here  # noqa: B018
    from beam_env.envs import memo, memory_cache  # the in-process cache's old module name

    with pytest.warns(DeprecationWarning, match="0.3.0; import it from beam_env.envs.memory_cache"):
        assert memo.clear_memory_cache is memory_cache.clear_memory_cache


def _private_names_of_envs() -> set[str]:
    """The private names beam_env.envs defines: its ``_functions`` and its classes' ``self._attributes``."""
    out: set[str] = set()
    for path in (PACKAGE / "envs").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and node.name.startswith("_"):
                out.add(node.name)
            elif (
                isinstance(node, ast.Attribute)
                and isinstance(node.ctx, ast.Store)
                and node.attr.startswith("_")
            ):
                out.add(node.attr)
    return {n for n in out if not n.startswith("__")}


def test_code_above_envs_uses_only_its_public_names():
    private = _private_names_of_envs()
    root = PACKAGE.parent
    files = [
        *root.glob("agents/**/*.py"),
        *root.glob("benchmarks/*.py"),
        root / "train.py",
        root / "evaluate.py",
    ]
    found = []
    for path in files:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("beam_env.envs"):
                found += [
                    f"{path.name}: from {node.module} import {a.name}"
                    for a in node.names
                    if a.name in private
                ]
            elif isinstance(node, ast.Attribute) and node.attr in private:
                owner = node.value
                if isinstance(owner, ast.Name) and owner.id in ("self", "cls"):
                    continue  # the class's own attribute (of the same name)
                found.append(f"{path.name}:{node.lineno}: .{node.attr}")
    assert not found, found


def test_benchmark_scripts_import_the_installed_packages():
    """The studies import beam_env and agents as installed (the README's `pip install -e .`), and each
    other as scripts of one folder: none edits sys.path."""
    scripts = sorted((PACKAGE.parent / "benchmarks").glob("*.py"))
    assert scripts
    assert not [p.name for p in scripts if "sys.path.insert" in p.read_text()]
