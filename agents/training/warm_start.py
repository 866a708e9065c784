"""PPO and SAC started from a taught MLP: the ``policy: GatedMlpPolicy`` entries of ``configs/ppo.yml``
and ``configs/sac.yml``.

With ``policy: GatedMlpPolicy`` the actor is the ES policy's network (:mod:`beam_agents.learned.sb3_gated`:
``GatedMlpPolicy`` for PPO, ``GatedSACPolicy`` for SAC, as SB3's ``MlpPolicy`` names each
algorithm's own class) and starts from one of

* ``init: PATH``: a saved ES policy file (``agents/pretrained/es-*.json`` or a run's
  ``es_best_model.json``), made for the same env id and env keywords (a relative path that does not
  exist from the working directory is read from the repository);
* ``imitate: oracle-lqr`` (the block) or ``imitate: oracle-rollout`` (the support): a DAgger student
  of the teacher (:func:`beam_agents.training.imitation.dagger`),
  taught here with the ``imitate_*`` keys (the fields of
  :class:`~beam_agents.training.imitation.DaggerSettings`) on the run's training seeds
  ``train_seed(S, i)``, ``i < imitate_pool``, as ES's ``imitate`` does.

The actor's size and command range are the policy keywords ``hidden`` and ``relative`` (with
``init``, the file's; if the keywords give them too they must agree). The student is written to the
run directory as ``student.json`` (an ES policy file: ``evaluate.py`` scores it
alone: ``--policies RUN/student.json``), so what PPO added can be measured.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from beam_agents.files.safe_loading import ModelFileError, sha256_of
from beam_agents.learned.es_policy import (
    ESPolicy,
    MLPParams,
    load_es_policy,
    load_start_policy,
    save_es_policy,
)
from beam_agents.training.errors import UsageError
from beam_agents.training.hyperparams import START_KEYS
from beam_agents.training.seeds import train_seed

__all__ = ["GATED_POLICY", "START_KEYS", "STUDENT_FILE", "StartPolicy", "check_start", "start_policy"]

GATED_POLICY = "GatedMlpPolicy"
"""The ``policy`` value that selects the gated policy of the run's algorithm
(:mod:`beam_agents.learned.sb3_gated`)."""

STUDENT_FILE = "student.json"
PACKAGE = Path(__file__).resolve().parents[1]
"""The agents/ folder (the installed beam_agents package)."""
ROOT = PACKAGE.parent


class StartPolicy:
    """The MLP the actor starts from, with the record of where it came from.

    Attributes
    ----------
    params : MLPParams
    record : dict
        ``{"init": path, "sha256": ...}`` or ``{"imitate": teacher, "rounds": [...], ...}``.
    """

    def __init__(self, params: MLPParams, record: dict[str, Any]) -> None:
        self.params, self.record = params, record


def _resolve(path: str) -> str:
    """``path`` as given if it exists (relative to the working directory), else relative to the
    repository (the shipped configs name committed files that way: ``agents/pretrained/...`` is the
    installed package's ``pretrained/`` outside a checkout)."""
    if Path(path).exists() or Path(path).is_absolute():
        return path
    in_repo = ROOT / path
    if in_repo.exists():
        return str(in_repo)
    head, _, rest = Path(path).as_posix().partition("/")
    in_package = PACKAGE / rest
    return str(in_package) if head == "agents" and in_package.exists() else path


def check_start(hp: dict[str, Any], policy_kwargs: dict[str, Any], read_init: bool = True) -> None:
    """Check the start keys of a config before a run directory is made (UsageError naming the key).

    Parameters
    ----------
    hp
        The hyperparameters.
    policy_kwargs
        Its policy keywords (evaluated).
    read_init
        Also check that the ``init`` file can be read as an ES policy (a new run; a resumed one
        takes its weights from its checkpoint).
    """
    given = [k for k in START_KEYS if k in hp]
    if hp.get("policy") != GATED_POLICY:
        if given:
            raise UsageError(f"{given} set the start of policy {GATED_POLICY}; this config's policy is "
                             f"{hp.get('policy', 'MlpPolicy')!r}")  # fmt: skip
        return
    init, teacher = hp.get("init") or "", hp.get("imitate") or ""
    if bool(init) == bool(teacher):
        raise UsageError("policy GatedMlpPolicy needs exactly one of init (an ES policy file) and imitate")
    if init and read_init:
        try:
            load_es_policy(_resolve(str(init)), name=f"init {init}")
        except ModelFileError as exc:
            raise UsageError(f"init: {exc}") from None
    if teacher:
        _dagger_settings(hp)
        for key in ("hidden", "relative"):
            if policy_kwargs.get(key) is None:
                raise UsageError(f"policy_kwargs: GatedMlpPolicy with imitate needs {key}")
        for key in ("imitate_pool", "imitate_workers"):
            value = hp.get(key, 1)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise UsageError(f"{key} must be an integer >= 1, got {value!r}")


def _dagger_settings(hp: dict[str, Any]) -> Any:
    from beam_agents.training.imitation import DaggerSettings

    try:
        return DaggerSettings.from_hyperparams(hp)
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def start_policy(
    hp: dict[str, Any], policy_kwargs: dict[str, Any], env_id: str, env_kwargs: dict[str, Any], seed: int,
    run_path: Path, log: Any = print,
) -> StartPolicy:  # fmt: skip
    """The actor's starting MLP for a new run (reads ``init`` or teaches by ``imitate``).

    Parameters
    ----------
    hp
        The run's hyperparameters (its ``init`` / ``imitate*`` keys).
    policy_kwargs
        The config's policy keywords (``hidden``, ``relative``).
    env_id, env_kwargs
        The run's env and its keywords (as the config gives them).
    seed
        The run seed (the DAgger fit's seed and its episodes' seeds).
    run_path
        The run directory (the student is saved there as ``student.json``).
    log
        Where progress goes.

    Raises
    ------
    UsageError
        Neither or both of ``init`` and ``imitate``, an unreadable or foreign ``init`` file, bad
        ``imitate_*`` values, or policy keywords that disagree with the file.
    """
    check_start({**hp, "policy": GATED_POLICY}, policy_kwargs, read_init=False)
    given, teacher = str(hp.get("init") or ""), hp.get("imitate") or ""
    if given:
        init = _resolve(given)
        try:
            policy = load_start_policy(
                init, env_id, env_kwargs, policy_kwargs.get("hidden"), policy_kwargs.get("relative")
            )  # fmt: skip
        except ModelFileError as exc:
            raise UsageError(f"init: {exc}") from None
        except ValueError as exc:  # made for another run
            raise UsageError(str(exc)) from None
        p = policy.params
        record: dict[str, Any] = {"init": given, "sha256": sha256_of(Path(init).read_bytes())}
    else:
        from beam_agents.files.env_kwargs import plain_env_kwargs
        from beam_agents.training.imitation import dagger

        settings = _dagger_settings(hp)
        hidden, relative = int(policy_kwargs["hidden"]), float(policy_kwargs["relative"])
        pool, workers = int(hp.get("imitate_pool", 1000)), int(hp.get("imitate_workers", 1))
        seeds = [train_seed(seed, i) for i in range(pool)]
        t0 = time.perf_counter()
        executor = None
        if workers > 1:
            from concurrent.futures import ProcessPoolExecutor

            executor = ProcessPoolExecutor(workers)
        try:
            mean, std, theta, rounds = dagger(
                env_id, plain_env_kwargs(env_kwargs), settings, hidden, relative, seeds, seed=seed,
                pool=executor, workers=workers, log=log,
            )  # fmt: skip
        finally:
            if executor is not None:
                executor.shutdown()
        from beam_agents.learned.es_policy import obs_layout

        p = MLPParams.from_flat(theta, mean, std, hidden, relative, *obs_layout(env_id, env_kwargs))
        record = {
            "imitate": teacher, "settings": dict(vars(settings)),
            "seeds": f"train_seed({seed}, i), i < {pool}", "rounds": rounds,
            "wall_s": time.perf_counter() - t0,
        }  # fmt: skip
    student = ESPolicy(p, env_id, dict(env_kwargs), name="student", provenance={"start": record})
    save_es_policy(run_path / STUDENT_FILE, student)
    return StartPolicy(p, record)
