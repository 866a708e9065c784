"""The names this package had before (0.1.x): ``agents`` and its flat modules, now ``beam_agents``.

The package in the repository's ``agents/`` folder imports as ``beam_agents`` (``agents`` is another
PyPI project's name, so an installed wheel must not claim it). Two kinds of old name still resolve:

* **in files**: a model saved with an old class path (an SB3 zip names
  ``agents.sb3_gated.GatedMlpPolicy``) loads the class at its home now (:func:`new_name`);
* **in a checkout**: run from the repository's root, ``import agents`` finds the folder itself; it
  then gives ``beam_agents`` (the same module objects, not a second copy), and ``agents.X`` or an old
  flat name (``agents.oracle``: :data:`MOVED`) the module at its home now, each with a
  ``DeprecationWarning`` that names the new path. The old names go in beam_env 0.3.0. Outside a
  checkout (an installed wheel) there is no ``agents``.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from types import ModuleType

__all__ = ["MOVED", "REMOVAL", "alias_checkout", "new_name"]

MOVED: dict[str, str] = {
    "agents.fixed": "beam_agents.baselines.fixed",
    "agents.stepwise": "beam_agents.baselines.stepwise",
    "agents.oracle": "beam_agents.references.oracle",
    "agents.lqr": "beam_agents.references.lqr",
    "agents.rollout": "beam_agents.references.rollout",
    "agents.es_policy": "beam_agents.learned.es_policy",
    "agents.sb3_policy": "beam_agents.learned.sb3_policy",
    "agents.sb3_gated": "beam_agents.learned.sb3_gated",
    "agents.atomic_files": "beam_agents.files.atomic",
    "agents.safe_files": "beam_agents.files.safe_loading",
    "agents.run_directory": "beam_agents.files.run_directory",
    "agents.evaluation_args": "beam_agents.evaluation.args",
    "agents.evaluation_envs": "beam_agents.evaluation.envs",
    "agents.evaluation_report": "beam_agents.evaluation.report",
}
"""Each old flat module path (before the rooms) and its home now (``agents.evaluation`` became a
package, ``beam_agents.evaluation``: its old names are in ``.episodes``, which the package re-exports)."""

REMOVAL = "0.3.0"


def new_name(module: str) -> str:
    """The module's name now: an old flat name by :data:`MOVED`, any other ``agents`` name with the
    ``beam_agents`` prefix; other names unchanged."""
    if module in MOVED:
        return MOVED[module]
    if module == "agents" or module.startswith("agents."):
        return "beam_" + module
    return module


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an ``agents`` name and loads it as the module at its home now (with a warning)."""

    def find_spec(
        self, fullname: str, path: object = None, target: object = None
    ) -> importlib.machinery.ModuleSpec | None:
        if new_name(fullname) == fullname:
            return None
        return importlib.machinery.ModuleSpec(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        new = new_name(spec.name)
        warnings.warn(
            f"{spec.name} is deprecated and will be removed in beam_env {REMOVAL}; import {new}",
            DeprecationWarning,
            stacklevel=2,
        )
        return importlib.import_module(new)

    def exec_module(self, module: ModuleType) -> None:  # the module at its new home is already run
        pass


def alias_checkout() -> None:
    """``agents`` (the checkout's folder, imported by its name from the repository's root) becomes
    ``beam_agents``, and every ``agents.*`` name resolves through :func:`new_name` (the finder goes
    first on ``sys.meta_path``, so no file is loaded twice under two names)."""
    warnings.warn(
        f"import agents is deprecated and will be removed in beam_env {REMOVAL}; import beam_agents",
        DeprecationWarning,
        stacklevel=3,
    )
    sys.modules["agents"] = importlib.import_module("beam_agents")
    if not any(isinstance(f, _Alias) for f in sys.meta_path):
        sys.meta_path.insert(0, _Alias())
