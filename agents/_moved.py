"""The modules agents/ had before its rooms (0.1.x), importable under their old names with a warning.

``import agents.oracle`` (or ``from agents.oracle import CEMOracle``) still works: it gives the module
at its new home (:data:`MOVED`), the same module object, with a ``DeprecationWarning`` that names the
new path; the old names go in beam_env 0.3.0. Models saved with an old class path (an SB3 zip
names ``agents.sb3_gated.GatedMlpPolicy``) load through it too.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from types import ModuleType

__all__ = ["MOVED", "install"]

MOVED: dict[str, str] = {
    "agents.fixed": "agents.baselines.fixed",
    "agents.stepwise": "agents.baselines.stepwise",
    "agents.oracle": "agents.references.oracle",
    "agents.lqr": "agents.references.lqr",
    "agents.rollout": "agents.references.rollout",
    "agents.es_policy": "agents.learned.es_policy",
    "agents.sb3_policy": "agents.learned.sb3_policy",
    "agents.sb3_gated": "agents.learned.sb3_gated",
    "agents.atomic_files": "agents.files.atomic",
    "agents.safe_files": "agents.files.safe_loading",
    "agents.run_directory": "agents.files.run_directory",
    "agents.evaluation_args": "agents.evaluation.args",
    "agents.evaluation_envs": "agents.evaluation.envs",
    "agents.evaluation_report": "agents.evaluation.report",
}
"""Each old module path and its home now (``agents.evaluation`` is now a package: its old names are
in ``agents.evaluation.episodes``, which the package re-exports)."""

REMOVAL = "0.3.0"


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an old module name and loads it as the module at its new home (with a warning)."""

    def find_spec(
        self, fullname: str, path: object = None, target: object = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED:
            return None
        return importlib.machinery.ModuleSpec(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        new = MOVED[spec.name]
        warnings.warn(
            f"{spec.name} is deprecated and will be removed in beam_env {REMOVAL}; import {new}",
            DeprecationWarning,
            stacklevel=2,
        )
        return importlib.import_module(new)

    def exec_module(self, module: ModuleType) -> None:  # the module at its new home is already run
        pass


def install() -> None:
    """Put the finder on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _Alias) for f in sys.meta_path):
        sys.meta_path.append(_Alias())
