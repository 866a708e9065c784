"""The callbacks of a training run: Ctrl-C, evaluation on fixed seeds, atomic checkpoints.

Evaluations and checkpoints happen at rollout boundaries (PPO's model changes only there; SAC's
rollout is ``train_freq`` steps) and are scheduled by the step counter, so a resumed run keeps the
schedule. Each writes its files atomically and records them in ``state.json`` after all of them.
"""

from __future__ import annotations

import signal
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback

from beam_agents.files.run_directory import RunDirectory
from beam_agents.training.checkpoint_files import save_model, save_replay_buffer, save_vecnormalize
from beam_agents.training.envs import env_rng_states
from beam_agents.training.seeds import EVAL_SEED_BASE

__all__ = ["AtomicCheckpoint", "GracefulInterrupt", "TimestepEval", "say"]


def say(text: str) -> None:
    """Print a line without breaking the progress bar."""
    try:
        from tqdm import tqdm

        tqdm.write(text)
    except ImportError:  # pragma: no cover - tqdm is a dependency
        print(text, flush=True)


class GracefulInterrupt(BaseCallback):
    """First Ctrl-C: stop at the next rollout boundary (then train.py saves); second: abort at once.

    PPO drops the rollout being collected, and SAC the step being taken, when a callback stops them,
    so the step counter is set back to the start of that rollout: the checkpoint then counts exactly
    the experience the model has learned from, and --resume loses no steps.

    Parameters
    ----------
    run_dir
        The run (its Monitor CSVs are counted).
    n_envs
        Training envs.

    Attributes
    ----------
    requested
        Ctrl-C was pressed.
    stopped
        Training was stopped for it.
    rollout_rows
        Lines of each Monitor CSV when the current rollout started.
    """

    def __init__(self, run_dir: RunDirectory, n_envs: int) -> None:
        super().__init__()
        self.run_dir = run_dir
        self.n_envs = n_envs
        self.requested = False
        self.stopped = False
        self._rollout_start_steps = 0
        self._previous: Any = None
        self._base_rows: list[int] = []
        self.rollout_rows: list[int] = []

    def current_rows(self) -> list[int]:
        """Lines of each Monitor CSV now: those at the start plus one per episode since."""
        episodes = self.training_env.env_method("get_episode_rewards")
        return [b + len(e) for b, e in zip(self._base_rows, episodes, strict=True)]

    def _handler(self, signum: int, frame: Any) -> None:
        self.requested = True
        signal.signal(signal.SIGINT, signal.default_int_handler)
        say(
            "\nCtrl-C: stopping at the next rollout boundary and saving a checkpoint "
            "(Ctrl-C again aborts, keeping the last complete checkpoint)"
        )

    def _on_training_start(self) -> None:
        self._previous = signal.signal(signal.SIGINT, self._handler)
        episodes = self.training_env.env_method("get_episode_rewards")
        rows = self.run_dir.monitor_rows(self.n_envs)
        self._base_rows = [r - len(e) for r, e in zip(rows, episodes, strict=True)]
        self.rollout_rows = rows

    def _on_training_end(self) -> None:
        if signal.getsignal(signal.SIGINT) == self._handler:
            signal.signal(signal.SIGINT, self._previous or signal.default_int_handler)

    def _on_rollout_start(self) -> None:
        self._rollout_start_steps = self.model.num_timesteps
        self.rollout_rows = self.current_rows()

    def _on_step(self) -> bool:
        if self.requested:
            self.model.num_timesteps = self._rollout_start_steps
            self.num_timesteps = self._rollout_start_steps
            self.stopped = True
            return False
        return True


class _AtRolloutBoundaries:
    """A callback's job (:meth:`_due`) at the first rollout boundary after every ``every`` steps.

    Scheduled by the step counter, so a resumed run keeps the schedule; skipped once Ctrl-C is
    pressed (``interrupt.requested``). It replaces the per-step schedule of the SB3 callback it is
    mixed into (whose ``_on_step`` would evaluate or save every ``eval_freq`` / ``save_freq`` calls).
    """

    every: int
    interrupt: GracefulInterrupt
    model: Any

    def _init_callback(self) -> None:
        super()._init_callback()  # type: ignore[misc]
        self.next_at = (self.model.num_timesteps // self.every + 1) * self.every

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        # at a rollout boundary every counted step has been learned from (PPO's model changes only there)
        n = int(self.model.num_timesteps)
        if n >= self.next_at and not self.interrupt.requested:
            self.next_at = (n // self.every + 1) * self.every
            self._due()

    def _due(self) -> None:
        raise NotImplementedError


class TimestepEval(_AtRolloutBoundaries, EvalCallback):
    """EvalCallback on fixed seeds, at rollout boundaries every ``eval_freq`` steps (so the schedule
    survives --resume), saving the best model and its VecNormalize statistics together, atomically.

    Parameters
    ----------
    eval_env
        One env per evaluation episode (:func:`beam_agents.training.envs.make_eval_env`).
    run_dir
        Where ``eval/evaluations.npz`` and ``best_model.zip`` go; an existing history is continued
        up to the state's checkpoint.
    state
        The run's ``state.json`` contents, updated in place (``best_mean_reward``,
        ``best_timesteps``) and written when a new best is saved.
    eval_episodes
        Episodes per evaluation.
    eval_freq
        Agent steps between evaluations.
    interrupt
        The run's :class:`GracefulInterrupt`: no evaluation once Ctrl-C is pressed.
    """

    def __init__(
        self,
        eval_env: Any,
        run_dir: RunDirectory,
        state: dict[str, Any],
        eval_episodes: int,
        eval_freq: int,
        interrupt: GracefulInterrupt,
    ) -> None:
        super().__init__(
            eval_env,
            n_eval_episodes=eval_episodes,
            eval_freq=1,
            log_path=str(run_dir.eval_dir),
            best_model_save_path=None,
            deterministic=True,
            verbose=0,
            warn=False,
        )
        self.run_dir = run_dir
        self.state = state
        self.every = eval_freq
        self.interrupt = interrupt
        best = state.get("best_mean_reward")
        self.best_mean_reward = -np.inf if best is None else float(best)
        history = run_dir.eval_history
        if history.is_file():  # continue the history of an interrupted run
            upto = int((state.get("checkpoint") or {}).get("num_timesteps", 0))
            with np.load(history) as h:
                keep = [i for i, t in enumerate(h["timesteps"]) if t <= upto]
                self.evaluations_timesteps = [int(h["timesteps"][i]) for i in keep]
                self.evaluations_results = [list(h["results"][i]) for i in keep]
                self.evaluations_length = [list(h["ep_lengths"][i]) for i in keep]

    def _due(self) -> None:
        self.evaluate_now()

    def evaluate_now(self) -> bool:
        """Evaluate the model now (on the same episodes as every evaluation); save it if it is the best."""
        self.num_timesteps = int(self.model.num_timesteps)
        self.eval_env.seed(EVAL_SEED_BASE)  # the same episodes at every evaluation
        best_before = self.best_mean_reward
        result = EvalCallback._on_step(self)  # the evaluation itself (the mixin replaced its schedule)
        returns = self.evaluations_results[-1]
        new_best = self.best_mean_reward > best_before
        if new_best:
            best = self.run_dir.best_model
            save_model(self.model, best)
            vn = self.model.get_vec_normalize_env()
            if vn is not None:
                save_vecnormalize(vn, RunDirectory.stats_file(best))
            self.state["best_mean_reward"] = float(self.best_mean_reward)
            self.state["best_timesteps"] = int(self.num_timesteps)
            self.run_dir.write_state(self.state)  # consistent with best_model.zip whatever happens next
        say(
            f"eval @ {self.num_timesteps:>9,d} steps: mean return {np.mean(returns):9.2f} "
            f"+/- {np.std(returns):7.2f}{'  (new best)' if new_best else ''}"
        )
        return result


class AtomicCheckpoint(_AtRolloutBoundaries, CheckpointCallback):
    """CheckpointCallback (model, VecNormalize, SAC's replay buffer) taken at rollout boundaries every
    ``save_freq`` steps, written atomically, recorded in state.json after all its files.

    Parameters
    ----------
    venv
        The training VecEnv (its envs' generator states are saved).
    run_dir
        Where the checkpoints (``checkpoints/``) and the latest model (``model.zip``) go.
    state
        The run's ``state.json`` contents, updated in place and written after each checkpoint.
    save_freq
        Agent steps between checkpoints.
    interrupt
        The run's :class:`GracefulInterrupt`: no scheduled checkpoint once Ctrl-C is pressed, and
        the Monitor rows each checkpoint records.
    """

    def __init__(
        self,
        venv: Any,
        run_dir: RunDirectory,
        state: dict[str, Any],
        save_freq: int,
        interrupt: GracefulInterrupt,
    ) -> None:
        super().__init__(
            save_freq=save_freq,
            save_path=str(run_dir.checkpoints),
            name_prefix=RunDirectory.CHECKPOINT_PREFIX,
            save_replay_buffer=True,
            save_vecnormalize=True,
        )
        self.venv = venv
        self.run_dir = run_dir
        self.state = state
        self.every = save_freq
        self.interrupt = interrupt

    def _due(self) -> None:
        self.save_now("running")

    def save_now(self, status: str) -> None:
        """Save a checkpoint now and record it in state.json with ``status``.

        Parameters
        ----------
        status
            ``"running"``, ``"interrupted"`` (the Monitor rows of the dropped rollout are not
            counted) or ``"finished"``.
        """
        run_dir = self.run_dir
        self.num_timesteps = n = int(self.model.num_timesteps)
        files: dict[str, Any] = {"num_timesteps": n}
        model_path = run_dir.checkpoint_file(n)
        save_model(self.model, model_path)
        files["model"] = run_dir.relative(model_path)
        vn = self.model.get_vec_normalize_env()
        if vn is not None:
            path = run_dir.checkpoint_file(n, "vecnormalize_", "json")
            save_vecnormalize(vn, path)
            files["vecnormalize"] = run_dir.relative(path)
        if getattr(self.model, "replay_buffer", None) is not None:
            path = run_dir.checkpoint_file(n, "replay_buffer_", "npz")
            save_replay_buffer(self.model, path)
            files["replay_buffer"] = run_dir.relative(path)
        files["env_rng"] = env_rng_states(self.venv)
        # the episodes of a rollout dropped by Ctrl-C are not the checkpoint's (see GracefulInterrupt)
        files["monitor_rows"] = (
            self.interrupt.rollout_rows if status == "interrupted" else self.interrupt.current_rows()
        )
        # the latest model at the top of the run directory too
        save_model(self.model, run_dir.model)
        if vn is not None:
            save_vecnormalize(vn, RunDirectory.stats_file(run_dir.model))
        self.state.update(status=status, num_timesteps=n, checkpoint=files)
        run_dir.write_state(self.state)
        keep = Path(files.get("replay_buffer", "")).name
        for old in run_dir.replay_buffers():
            if old.name != keep:
                old.unlink(missing_ok=True)  # replay buffers are large: keep the latest only
