"""``learning_curve.png``: a run's evaluation and training returns against its step counter."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from beam_agents.files.atomic import atomic_write
from beam_agents.files.run_directory import RunDirectory

__all__ = ["plot_learning_curve"]


def plot_learning_curve(
    run_dir: RunDirectory, title: str, reference: dict[str, float] | None = None, repeat: int = 1
) -> Path | None:
    """Plot the run's evaluations (``eval/evaluations.npz``) and training returns (``logs/``).

    Parameters
    ----------
    run_dir
        The run.
    title
        The plot's title.
    reference
        Horizontal lines, ``{label: return}`` (the baseline on the evaluation seeds).
    repeat
        Env steps per agent step (the x axis counts agent steps).

    Returns
    -------
    Path or None
        ``learning_curve.png``, or None when there is nothing to plot yet.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    train_x, train_y = [], []
    for progress in run_dir.progress_files():
        try:
            with open(progress) as handle:
                for row in csv.DictReader(handle):
                    if row.get("rollout/ep_rew_mean") and row.get("time/total_timesteps"):
                        train_x.append(float(row["time/total_timesteps"]))
                        train_y.append(float(row["rollout/ep_rew_mean"]))
        except (OSError, ValueError):
            continue
    if train_x:
        ax.plot(train_x, train_y, color="0.6", lw=1, label="training episodes (mean of the last 100)")
    history = run_dir.eval_history
    if history.is_file():
        with np.load(history) as h:
            t, r = h["timesteps"], h["results"]
        if len(t):
            # the same episodes at every evaluation, so the means are comparable along the curve (the
            # spread across episodes is mostly the maneuvers' and would hide the trend)
            label = f"evaluation (mean of {r.shape[1]} fixed seeds)"
            ax.plot(t, r.mean(axis=1), "o-", color="C0", ms=3, label=label)
    for i, (label, value) in enumerate((reference or {}).items()):
        ax.axhline(value, color=f"C{i + 1}", ls="--", lw=1, label=label)
    if not ax.lines:
        plt.close(fig)
        return None
    ax.set_xlabel("environment steps" if repeat == 1 else f"agent steps ({repeat} environment steps each)")
    ax.set_ylabel("episode return")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    out = run_dir.learning_curve_file
    atomic_write(out, lambda handle: fig.savefig(handle, format="png", dpi=110))
    plt.close(fig)
    return out
