"""What evaluate.py shows: the table of results and the plots (time histories, mean returns)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["print_table", "save_bar_chart", "save_plot"]


def print_table(results: dict[str, dict[str, Any]], reference: str | None) -> None:
    """Print each policy's mean return with its 95 % interval, RMS and peak tip deflection (mm) and,
    with a ``reference``, its paired difference from it (``diff_vs_reference``).

    Parameters
    ----------
    results
        :func:`beam_agents.evaluation.episodes.summarize` of each policy, by name.
    reference
        The reference policy's name, or None (no differences).
    """
    head = f"{'policy':<20} {'mean return [95% interval]':>34} {'RMS tip mm':>10} {'peak tip mm':>11}"
    if reference:
        head += f"   {'vs ' + reference + ' (paired) [95% interval]':>44}"
    print(head)
    print("-" * len(head))
    for name, r in results.items():
        lo, hi = r["ci95_return"]
        line = f"{name:<20} {r['mean_return']:>12.2f} [{lo:>9.2f}, {hi:>9.2f}] "
        line += f"{1e3 * r['rms_tip']:>10.4f} {1e3 * r['max_tip']:>11.4f}"
        if reference:
            d = r["diff_vs_reference"]
            lo, hi = d["ci95"]
            line += f"   {d['mean']:>+10.2f} [{lo:>+9.2f}, {hi:>+9.2f}] ({100 * d['relative']:>+6.1f}%)"
        print(line)


def save_plot(histories: dict[str, dict[str, Any]], env_id: str, seed: int, out_dir: Path) -> Path:
    """x0(t) in dm and the tip deflection in cm for each policy (the paper's Fig 5 style), and the tip's
    vibration about its quasi-static equilibrium in mm (what the vibration tier scores).

    Parameters
    ----------
    histories
        :func:`beam_agents.evaluation.episodes.run_episode`'s record of each policy, by name.
    env_id, seed
        The episode, for the title and the file name.
    out_dir
        Where the PNG goes (made if needed).

    Returns
    -------
    Path
        ``{out_dir}/{EnvName}_seed{seed}.png``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax0, ax1, ax2) = plt.subplots(3, 1, sharex=True, figsize=(8, 8))
    for name, h in histories.items():
        ax0.plot(h["time"], 10.0 * h["x0"], label=name)
        ax1.plot(h["time"], 100.0 * h["tip"], label=name)
        ax2.plot(h["time"], 1e3 * (h["tip"] - h["tip_static"]), label=name, lw=0.9)
    ax0.set_ylabel("x0 [dm]")
    ax1.set_ylabel("tip deflection [cm]")
    ax2.set_ylabel("tip vibration [mm]")
    ax2.set_xlabel("t [s]")
    ax0.set_title(f"{env_id}, seed {seed}")
    ax0.legend(loc="best", fontsize="small")
    for ax in (ax0, ax1, ax2):
        ax.grid(alpha=0.3)
    return _save(fig, out_dir / f"{env_id.split('/')[-1]}_seed{seed}.png")


def save_bar_chart(results: dict[str, dict[str, Any]], env_id: str, out_dir: Path) -> Path:
    """The mean return of each policy with its 95 % interval.

    Returns
    -------
    Path
        ``{out_dir}/{EnvName}_returns.png``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(results)
    means = [results[n]["mean_return"] for n in names]
    half = [results[n]["mean_return"] - results[n]["ci95_return"][0] for n in names]
    fig, ax = plt.subplots(figsize=(1.2 * len(names) + 2, 3.5))
    ax.bar(names, means, yerr=half, capsize=4, color="tab:blue", alpha=0.8)
    ax.set_ylabel("mean return (95% interval)")
    ax.set_title(env_id)
    ax.grid(axis="y", alpha=0.3)
    return _save(fig, out_dir / f"{env_id.split('/')[-1]}_returns.png")


def _save(fig: Any, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
