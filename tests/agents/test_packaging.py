"""What the wheel holds: pyproject's package list against the folders, the package data, the console
scripts, and configs that name only files the wheel ships (the wheel itself: .ci/wheel_check)."""

from __future__ import annotations

from pathlib import Path

import tomllib
import yaml

REPO = Path(__file__).resolve().parents[2]
PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text())
SETUPTOOLS = PYPROJECT["tool"]["setuptools"]


def _folders(root: Path, name: str) -> set[str]:
    """The packages under ``root`` (folders with an ``__init__.py``), named from ``name``."""
    return {
        ".".join((name, *p.parent.relative_to(root).parts))
        for p in root.rglob("__init__.py")
        if "__pycache__" not in p.parts
    }


def test_the_package_list_is_the_folders():
    listed = set(SETUPTOOLS["packages"])
    found = _folders(REPO / "beam_env", "beam_env") | _folders(REPO / "agents", "beam_agents")
    assert listed == found | {"beam_agents.scripts", "beam_agents.configs"}
    assert SETUPTOOLS["package-dir"] == {
        "beam_agents": "agents",
        "beam_agents.scripts": ".",
        "beam_agents.configs": "configs",
    }
    assert not any(name == "agents" or name.startswith("agents.") for name in listed)  # PyPI's name
    # the scripts' package holds the two scripts and the root's __init__.py, nothing else
    assert {p.name for p in REPO.glob("*.py")} == {"__init__.py", "train.py", "evaluate.py"}


def test_package_data_covers_the_shipped_agents_and_the_configs():
    data = SETUPTOOLS["package-data"]
    shipped = {
        p.relative_to(REPO / "agents") for p in (REPO / "agents" / "pretrained").rglob("*") if p.is_file()
    }
    globbed = {p.relative_to(REPO / "agents") for g in data["beam_agents"] for p in (REPO / "agents").glob(g)}
    assert shipped and shipped == globbed
    configs = {p.name for p in (REPO / "configs").iterdir()}
    assert configs == {p.name for g in data["beam_agents.configs"] for p in (REPO / "configs").glob(g)}


def test_console_scripts_are_the_two_scripts_mains():
    import importlib

    scripts = PYPROJECT["project"]["scripts"]
    assert scripts == {
        "beam-env-train": "beam_agents.scripts.train:main",
        "beam-env-evaluate": "beam_agents.scripts.evaluate:main",
    }
    for target in scripts.values():
        module, _, function = target.partition(":")
        assert callable(getattr(importlib.import_module(module), function))
    assert PYPROJECT["project"]["readme"] == "README.md"


def _strings(node):
    if isinstance(node, dict):
        for value in node.values():
            yield from _strings(value)
    elif isinstance(node, list):
        for value in node:
            yield from _strings(value)
    elif isinstance(node, str):
        yield node


def test_no_config_names_a_file_outside_what_the_wheel_ships():
    from beam_agents.training.warm_start import _resolve

    for config in (REPO / "configs").glob("*.yml"):
        for value in _strings(yaml.safe_load(config.read_text())):
            assert not value.startswith("benchmarks/"), (config.name, value)
            if value.endswith(".json"):  # a start file: shipped with the agents, found from anywhere
                assert value.startswith("agents/pretrained/") and Path(_resolve(value)).is_file(), value
