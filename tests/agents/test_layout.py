"""The layout of agents/: rooms that import one way (lazy imports too), no cycle between modules, and
the old flat module names resolving to the new homes with a warning."""

from __future__ import annotations

import ast
import graphlib
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

import beam_agents
from beam_agents._moved import MOVED

PACKAGE = Path(beam_agents.__file__).parent

ROOMS = ("files", "baselines", "references", "learned", "evaluation", "training")
"""Each room may import the rooms before it (and the top-level modules), never one after it."""
TOP = {"base", "checks", "action_repeat", "observer", "native_vec_env", "_moved", "workers"}
"""The top-level modules below every room; ``registry`` and the package's ``__init__`` list the rooms."""


def _module(path: Path) -> str:
    """The module a file of the ``agents/`` folder is: ``beam_agents.*`` (the package's import name)."""
    parts = ("beam_agents", *path.relative_to(PACKAGE).with_suffix("").parts)
    return ".".join(parts).removesuffix(".__init__")


def _imports(path: Path) -> set[str]:
    """The agents modules a file imports anywhere in it (lazy imports in functions too)."""
    out: set[str] = set()
    package = _module(path) if path.name == "__init__.py" else _module(path).rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            mod = node.module or ""
            if node.level:
                base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                mod = f"{base}.{mod}" if mod else base
            if mod == "beam_agents":  # from beam_agents import x: x may be a module
                out.update(f"beam_agents.{a.name}" for a in node.names)
            elif mod.startswith("beam_agents."):
                out.add(mod)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("beam_agents."))
    return out


def _modules() -> dict[str, set[str]]:
    mods = {_module(p): _imports(p) for p in PACKAGE.rglob("*.py")}
    return {m: {i for i in imps if i in mods and i != m} for m, imps in mods.items()}


def _room(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 2 else ("top" if parts[-1] in TOP else parts[-1])


def test_the_top_level_holds_the_rooms_and_a_few_shared_modules():
    flat = {p.stem for p in PACKAGE.glob("*.py")} - {"__init__"}
    assert flat == TOP | {"registry"}, flat
    assert {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()} == set(ROOMS)


def test_rooms_import_one_way():
    order = {"top": -1, **{r: i for i, r in enumerate(ROOMS)}, "registry": len(ROOMS) - 1}
    bad = []
    for m, imps in _modules().items():
        if m == "beam_agents":
            continue
        for i in imps:
            if i == "beam_agents":
                continue
            a, b = _room(m), _room(i)
            if a != b and order[b] > order[a]:
                bad.append(f"{m} -> {i}")
    assert not bad, bad


def test_no_import_cycle_between_modules_lazy_imports_included():
    graph = _modules()
    graph["beam_agents"] = set()  # the package's listing imports its public names
    try:  # the standard library's topological sort names a cycle if there is one
        tuple(graphlib.TopologicalSorter(graph).static_order())
    except graphlib.CycleError as exc:
        raise AssertionError(f"import cycle: {' -> '.join(exc.args[1])}") from None


@pytest.mark.parametrize("old", sorted(MOVED))
def test_the_old_names_resolve_in_a_checkout_to_the_modules_now_with_a_warning(old):
    """Run from the repository's root, ``import agents`` (the folder) is ``beam_agents`` and the old flat
    names are the modules at their homes now; each warns."""
    code = (
        "import warnings, importlib\n"
        "with warnings.catch_warnings(record=True) as caught:\n"
        "    warnings.simplefilter('always')\n"
        "    import agents\n"
        "    print('checkout:', caught[-1].message)\n"
        f"    module = importlib.import_module({old!r})\n"
        "    print('warned:', caught[-1].message)\n"
        f"print(module is importlib.import_module({MOVED[old]!r}),"
        " agents is importlib.import_module('beam_agents'))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=PACKAGE.parent, capture_output=True, text=True, check=True
    ).stdout
    assert "checkout: import agents is deprecated" in out and "import beam_agents" in out, out
    assert f"warned: {old} is deprecated" in out and MOVED[old] in out and "0.3.0" in out, out
    assert out.strip().endswith("True True"), out


def test_a_model_zip_naming_an_old_class_path_loads_safely(tmp_path):
    """The shipped tier agents' zips name ``beam_agents.sb3_gated.GatedMlpPolicy``: the safe loader takes the
    class at its new home."""
    from beam_agents.registry import load_policy

    policy = load_policy("ppo", "beam_env/SlidingMassVibration-v0")
    assert type(policy.model.policy).__module__ == "beam_agents.learned.sb3_gated"
    assert importlib.import_module("beam_agents.learned.sb3_gated").GatedMlpPolicy is type(
        policy.model.policy
    )


def test_the_reference_classes_are_named_for_their_command_line_names_and_the_old_names_warn():
    from beam_agents.references import lqr, oracle
    from beam_agents.registry import POLICIES

    assert {"oracle-lqr", "oracle-mpc", "oracle-rollout", "oracle"} <= set(POLICIES)
    for module, old, new in (
        (lqr, "CoriolisLQR", "LQROracle"),
        (oracle, "RecedingHorizonOracle", "MPCOracle"),
    ):
        with pytest.warns(DeprecationWarning, match=f"0.3.0; it is {module.__name__}.{new}"):
            assert getattr(module, old) is getattr(module, new)
    with pytest.warns(DeprecationWarning, match="MPCOracle"):
        assert beam_agents.RecedingHorizonOracle is oracle.MPCOracle
