"""The run directory: the one place that knows where ``train.py`` puts each file of a run.

``train.py`` (through :mod:`beam_agents.training`) writes a run with :class:`RunDirectory`, and
:mod:`beam_agents.learned.sb3_policy` reads a run back with it (which model a directory stands for, where a
model's statistics are, the run's ``config.yml``)::

    config.yml                     the resolved settings (algo, env, seeds, hyperparameters, versions)
    hyperparams.yml                the hyperparameters alone, zoo layout: reusable with --config / -conf
    state.json                     progress: status, num_timesteps, the latest complete checkpoint
    model.zip                      latest model (end of training, Ctrl-C, or the last checkpoint)
    model_vecnormalize.json        its VecNormalize statistics (JSON: loading them runs no code)
    best_model.zip                 best mean return on the evaluation seeds (what evaluate.py loads)
    best_model_vecnormalize.json   the statistics saved with it
    checkpoints/                   model_{N}_steps.zip, model_vecnormalize_{N}_steps.json,
                                   model_replay_buffer_{N}_steps.npz (SAC; the latest only)
    monitor/                       Monitor CSVs of the training envs ({i}.monitor.csv)
    logs/segment-{k}/progress.csv  SB3's CSV log of each training segment (k = 0, then one per --resume)
    eval/evaluations.npz           EvalCallback's history (timesteps, returns per evaluation episode)
    learning_curve.png             evaluation and training returns against environment steps
    comparison.json                the agent against the baselines on the validation seeds

An ES run (``train.py --algo es``, :mod:`beam_agents.training.es_run`) has ``config.yml``,
``hyperparams.yml``, ``state.json``, ``comparison.json`` and ``learning_curve.png`` as above, and
instead of the zips and their statistics::

    es_model.json                  the latest centre of the search (beam_agents.learned.es_policy, plain JSON)
    es_best_model.json             the best centre on the evaluation seeds (what evaluate.py loads)
    es_state.json                  everything needed to continue the search (--resume)
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import yaml

from beam_agents.files.atomic import atomic_text, atomic_write
from beam_agents.files.safe_loading import ModelFileError

__all__ = ["RunDirectory", "RunFileError"]


class RunFileError(ModelFileError):
    """A run file (``config.yml``, ``state.json``) that is there but cannot be read as train.py's.

    Parameters
    ----------
    message
        What is wrong, naming the file.
    path
        The file.
    reason
        The short cause (the name of the parser's exception, or what is missing).
    """

    def __init__(self, message: str, path: Path, reason: str) -> None:
        super().__init__(message)
        self.path = path
        self.reason = reason


class RunDirectory:
    """The files of one training run, for writing (train.py) and reading (beam_agents.learned.sb3_policy).

    Parameters
    ----------
    path
        The run directory (it need not exist yet).
    """

    CONFIG = "config.yml"
    HYPERPARAMS = "hyperparams.yml"
    STATE = "state.json"
    MODEL = "model.zip"
    BEST_MODEL = "best_model.zip"
    ES_MODEL = "es_model.json"
    ES_BEST_MODEL = "es_best_model.json"
    ES_STATE = "es_state.json"
    COMPARISON = "comparison.json"
    LEARNING_CURVE = "learning_curve.png"
    CHECKPOINT_PREFIX = "model"
    STATS_SUFFIX = "_vecnormalize"

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    def __repr__(self) -> str:
        return f"RunDirectory({str(self.path)!r})"

    # ------------------------------------------------------------------ where each file goes
    @property
    def config_file(self) -> Path:
        """``config.yml``: the resolved settings of the run."""
        return self.path / self.CONFIG

    @property
    def hyperparams_file(self) -> Path:
        """``hyperparams.yml``: the hyperparameters in the zoo layout (keyed by env id)."""
        return self.path / self.HYPERPARAMS

    @property
    def state_file(self) -> Path:
        """``state.json``: progress and the latest complete checkpoint."""
        return self.path / self.STATE

    @property
    def model(self) -> Path:
        """``model.zip``: the latest model."""
        return self.path / self.MODEL

    @property
    def best_model(self) -> Path:
        """``best_model.zip``: the best model on the evaluation seeds."""
        return self.path / self.BEST_MODEL

    @property
    def es_model(self) -> Path:
        """``es_model.json``: an ES run's latest centre."""
        return self.path / self.ES_MODEL

    @property
    def es_best_model(self) -> Path:
        """``es_best_model.json``: an ES run's best centre on the evaluation seeds."""
        return self.path / self.ES_BEST_MODEL

    @property
    def es_state(self) -> Path:
        """``es_state.json``: an ES run's search state."""
        return self.path / self.ES_STATE

    @property
    def comparison_file(self) -> Path:
        """``comparison.json``: the final comparison on the validation seeds."""
        return self.path / self.COMPARISON

    @property
    def learning_curve_file(self) -> Path:
        """``learning_curve.png``."""
        return self.path / self.LEARNING_CURVE

    @property
    def checkpoints(self) -> Path:
        """``checkpoints/``."""
        return self.path / "checkpoints"

    @property
    def monitor(self) -> Path:
        """``monitor/``: the training envs' Monitor CSVs."""
        return self.path / "monitor"

    @property
    def eval_dir(self) -> Path:
        """``eval/``: EvalCallback's log folder."""
        return self.path / "eval"

    @property
    def eval_history(self) -> Path:
        """``eval/evaluations.npz``: EvalCallback's history."""
        return self.eval_dir / "evaluations.npz"

    def monitor_csv(self, rank: int) -> Path:
        """The Monitor CSV of training env ``rank``."""
        return self.monitor / f"{rank}.monitor.csv"

    def log_dir(self, segment: int) -> Path:
        """SB3's log folder of training segment ``segment`` (0, then one per ``--resume``)."""
        return self.path / "logs" / f"segment-{segment}"

    def progress_files(self) -> list[Path]:
        """The ``progress.csv`` of every segment, in segment order."""
        return sorted(
            (self.path / "logs").glob("segment-*/progress.csv"),
            key=lambda p: int(p.parent.name.split("-")[1]),
        )

    def checkpoint_file(self, num_timesteps: int, kind: str = "", extension: str = "zip") -> Path:
        """A checkpoint's file: ``checkpoints/model_{kind}{N}_steps.{extension}``.

        Parameters
        ----------
        num_timesteps
            The checkpoint's step count N.
        kind
            ``""`` (the model), ``"vecnormalize_"`` or ``"replay_buffer_"`` (SB3 CheckpointCallback's
            naming).
        extension
            ``"zip"``, ``"json"`` or ``"npz"``.
        """
        return self.checkpoints / f"{self.CHECKPOINT_PREFIX}_{kind}{num_timesteps}_steps.{extension}"

    def replay_buffers(self) -> list[Path]:
        """The replay-buffer files in ``checkpoints/``."""
        return list(self.checkpoints.glob(f"{self.CHECKPOINT_PREFIX}_replay_buffer_*_steps.*"))

    def relative(self, path: Path) -> str:
        """``path`` relative to the run directory (as state.json records files)."""
        return str(Path(path).relative_to(self.path))

    @classmethod
    def stats_file(cls, model_path: Path) -> Path:
        """The statistics train.py saves with a model: ``{stem}_vecnormalize.json`` beside it."""
        return model_path.with_name(f"{model_path.stem}{cls.STATS_SUFFIX}.json")

    @classmethod
    def stats_stems(cls, model_path: Path) -> list[str]:
        """Names (without suffix) of the statistics of a model zip in train.py's layout, best first.

        ``{stem}_vecnormalize`` (``model.zip``, ``best_model.zip``, the shipped agents), then for a
        checkpoint ``model_{N}_steps.zip`` its ``model_vecnormalize_{N}_steps``.
        """
        stem = model_path.stem
        names = [f"{stem}{cls.STATS_SUFFIX}"]
        m = re.fullmatch(r"(.*)_(\d+)_steps", stem)
        if m:  # train.py's (and SB3 CheckpointCallback's) checkpoint naming
            names.append(f"{m.group(1)}{cls.STATS_SUFFIX}_{m.group(2)}_steps")
        return names

    # ------------------------------------------------------------------ reading a run back
    def final_model(self) -> Path | None:
        """The model the run stands for: ``best_model.zip`` if there is one, else ``model.zip``, else None."""
        for candidate in (self.best_model, self.model):
            if candidate.is_file():
                return candidate
        return None

    @classmethod
    def of_model(cls, model_path: Path) -> RunDirectory | None:
        """The run a model zip belongs to: its folder, or the one above (a checkpoint), with a config.yml."""
        for folder in (model_path.parent, model_path.parent.parent):
            if (folder / cls.CONFIG).is_file():
                return cls(folder)
        return None

    def read_config(self) -> Any:
        """``config.yml`` as parsed YAML (None if the file is missing).

        Raises
        ------
        RunFileError
            The file is there but is not readable YAML (``reason``: the exception's name).
        """
        path = self.config_file
        if not path.is_file():
            return None
        try:
            return yaml.safe_load(path.read_text())
        except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
            raise RunFileError(
                f"{path}: damaged run config ({type(exc).__name__})", path, type(exc).__name__
            ) from exc

    def read_state(self) -> dict[str, Any]:
        """``state.json`` ({} if there is none).

        Raises
        ------
        RunFileError
            The file is damaged: not JSON, or not an object whose ``checkpoint`` is null or has
            ``num_timesteps`` (int) and ``model`` (str). The message says what is expected.
        """
        path = self.state_file
        if not path.is_file():
            return {}
        try:
            state = json.loads(path.read_text())
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise RunFileError(
                f"{path} is damaged ({type(exc).__name__}: {exc}); it records the last complete checkpoint",
                path,
                type(exc).__name__,
            ) from None
        ckpt = state.get("checkpoint") if isinstance(state, dict) else None
        if not isinstance(state, dict) or not (
            ckpt is None
            or isinstance(ckpt, dict)
            and isinstance(ckpt.get("num_timesteps"), int)
            and isinstance(ckpt.get("model"), str)
        ):
            raise RunFileError(
                f"{path} is damaged (expected a JSON object whose 'checkpoint' is null or has "
                f"'num_timesteps' and 'model')",
                path,
                "structure",
            )
        return state

    def monitor_rows(self, n_envs: int) -> list[int]:
        """Lines in each training env's Monitor CSV now (0 for a missing one)."""
        rows = []
        for i in range(n_envs):
            try:
                rows.append(len(self.monitor_csv(i).read_bytes().splitlines(keepends=True)))
            except OSError:
                rows.append(0)
        return rows

    # ------------------------------------------------------------------ writing a run
    @staticmethod
    def new_state() -> dict[str, Any]:
        """``state.json`` of a run that has not trained yet."""
        return {
            "status": "starting",
            "num_timesteps": 0,
            "checkpoint": None,
            "best_mean_reward": None,
            "segments": 0,
            "wall_s": 0.0,
        }

    def write_state(self, state: dict[str, Any]) -> None:
        """Write ``state.json`` atomically."""
        atomic_text(self.state_file, json.dumps(state, indent=1) + "\n")

    def write_config(self, config: dict[str, Any], env_id: str, hyperparams: dict[str, Any]) -> None:
        """Write ``config.yml`` (``config`` as is) and ``hyperparams.yml`` (``{env_id: hyperparams}``)."""
        atomic_text(self.config_file, yaml.safe_dump(config, sort_keys=False))
        atomic_text(self.hyperparams_file, yaml.safe_dump({env_id: hyperparams}, sort_keys=False))

    def truncate_monitors(self, rows: list[int]) -> None:
        """Cut each Monitor CSV back to ``rows[i]`` lines (the episodes of rollouts dropped after a
        checkpoint are not the resumed run's)."""
        for i, n in enumerate(rows):
            path = self.monitor_csv(i)
            if path.is_file():
                lines = path.read_bytes().splitlines(keepends=True)
                if len(lines) > n:
                    atomic_write(path, lambda handle, keep=lines[:n]: handle.write(b"".join(keep)))

    def remove_models(self) -> None:
        """Delete the top-level models and their statistics (a run restarted from step 0)."""
        for model in (self.model, self.best_model):
            model.unlink(missing_ok=True)
            self.stats_file(model).unlink(missing_ok=True)
