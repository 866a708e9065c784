"""Train PPO or SAC (Stable-Baselines3), or ES, on a beam_env environment, then compare it with the baselines.

    python train.py                                      # PPO on SlidingMassBeam-v0 (configs/ppo.yml)
    python train.py --algo sac --env beam_env/MovableSupportBeam-v0
    python train.py --env beam_env/SlidingMassVibration-v0   # DAgger from oracle-lqr, then ES (es.yml)
    python train.py --algo ppo --env beam_env/SlidingMassVibration-v0   # DAgger, then PPO (ppo.yml)
    python train.py --timesteps 20000 --out runs/quick   # a short run into a chosen directory
    python train.py --resume runs/quick                  # continue an interrupted (or finished) run

Hyperparameters come from ``configs/{algo}.yml`` (or ``--config FILE``), keyed by env id in the
rl-baselines3-zoo layout, so the same file works with ``python -m rl_zoo3.train -conf FILE``; the keys
are described in :mod:`beam_agents.training.hyperparams`. With an ActionRepeat ``env_wrapper`` every agent
step, and so ``n_timesteps``, ``--timesteps``, ``--eval-freq`` and ``--save-freq``, counts ``repeat``
env steps.

The run directory (``--out DIR``, default ``runs/{algo}-{EnvName}-s{seed}-{date}-{time}``) is laid out
as :mod:`beam_agents.files.run_directory` describes; the seeds of every ``reset(seed=...)`` are listed in
:mod:`beam_agents.training.seeds` (0 - 9_999 are never used: they are reserved for reported results).
``--seed S`` also seeds torch, numpy and the action-space sampling (SAC's warm-up) through SB3.

Ctrl-C stops at the next rollout boundary (PPO: after the rollout being collected is dropped or the
update being made is finished; SAC: after the current step), saves a checkpoint whose step count is
exactly the experience the model has learned from, and exits with code 130; ``--resume DIR`` then
continues with the same settings and timestep counter. A second Ctrl-C aborts at once, keeping the
last complete checkpoint. Every model and statistics file is written to a temporary file and moved
into place (``os.replace``), so a crash never leaves a half-written file where a good one was.

The script reads top to bottom: parse the command line, open the run (new or resumed), build the
model and its callbacks, learn, report (the comparison on the validation seeds, the learning curve).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import shlex
import sys
import time
from pathlib import Path

from beam_agents.files.run_directory import RunDirectory, RunFileError
from beam_agents.files.safe_loading import ModelFileError
from beam_agents.learned.catalogue import env_name
from beam_agents.learned.sb3_files import ENV_ATTRIBUTE, REPEAT_ATTRIBUTE
from beam_agents.training.errors import UsageError
from beam_agents.training.run_config import ALGOS, DEFAULT_ENV, RunConfig

EXIT_INTERRUPTED = 130


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        description="Train PPO, SAC or ES on a beam_env environment, then compare it with the baselines.",
        epilog="The run directory: agents/files/run_directory.py; seeds: agents/training/seeds.py; "
        "Ctrl-C and --resume: train.py's docstring.",
    )
    p.add_argument(
        "--algo",
        choices=ALGOS,
        default=None,
        help="algorithm (default: es on the vibration tier's ids, else ppo)",
    )
    p.add_argument("--env", default=None, help=f"env id (default: {DEFAULT_ENV})")
    p.add_argument(
        "--timesteps",
        type=int,
        default=None,
        help="total agent steps (default: n_timesteps of the config); each is `repeat` env steps when "
        "the config's env_wrapper is ActionRepeat, else one",
    )
    p.add_argument("--seed", type=int, default=None, help="run seed S >= 0 (default: 0)")
    p.add_argument("--n-envs", type=int, default=None, help="training envs (default: n_envs of the config)")
    p.add_argument(
        "--config", type=Path, default=None, help="hyperparameter YAML (default: configs/{algo}.yml)"
    )
    p.add_argument(
        "--out", type=Path, default=None, help="run directory (default: runs/{algo}-{EnvName}-s{seed}-{time})"
    )
    p.add_argument("--resume", type=Path, default=None, metavar="DIR", help="continue the run in DIR")
    p.add_argument("--device", default="cpu", help="torch device (default: cpu)")
    p.add_argument(
        "--eval-freq",
        type=int,
        default=None,
        help="agent steps between evaluations (default: n_timesteps / 20)",
    )
    p.add_argument("--eval-episodes", type=int, default=10, help="episodes per evaluation (default: 10)")
    p.add_argument(
        "--save-freq",
        type=int,
        default=None,
        help="agent steps between checkpoints (default: n_timesteps / 10)",
    )
    p.add_argument(
        "--compare-episodes",
        type=int,
        default=None,
        help="validation episodes of the final comparison with the baselines (0: skip; default: 10)",
    )
    p.add_argument(
        "--torch-threads",
        type=int,
        default=1,
        help="torch CPU threads (default 1: small networks run slower with more on a shared machine)",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="ES: pieces each generation is split over, one process or Ray task each (default: the "
        "config's workers; the search's numbers do not depend on it, a DAgger start's do)",
    )
    p.add_argument(
        "--ray-address",
        default=None,
        metavar="ADDR",
        help="ES: run the pieces as Ray tasks on this cluster (auto, host:6379, or local: a Ray on this "
        "machine); a task whose worker is lost runs again (pip install '.[ray]')",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--dummy-vec-env",
        action="store_true",
        help="train on DummyVecEnv over single envs even when the env has a native vector env "
        "(the same numbers, slower)",
    )
    p.add_argument(
        "--ship",
        action="store_true",
        help="when done, copy the best model and its statistics to agents/pretrained/{algo}-{EnvName}.* "
        "(the shipped agents), with a provenance file",
    )
    return p.parse_args(argv)


def installed() -> bool:
    """Whether this runs as the console script ``beam-env-train`` (an installed wheel), not ``train.py``."""
    return Path(sys.argv[0]).name.startswith("beam-env-")


def command_line() -> str:
    return shlex.join([*(["beam-env-train"] if installed() else ["python", "train.py"]), *sys.argv[1:]])


def check_ray(args: argparse.Namespace, cfg: RunConfig) -> None:
    """Refuse ``--ray-address`` before any file is written: it is for ES runs, and needs Ray."""
    if not args.ray_address:
        return
    if cfg.algo != "es":
        raise UsageError(f"--ray-address is for ES runs (--algo es); this run is {cfg.algo}")
    import importlib.util

    if importlib.util.find_spec("ray") is None:
        raise UsageError("--ray-address needs Ray: pip install -c constraints.txt '.[ray]'")


def new_run(args: argparse.Namespace) -> tuple[RunDirectory, RunConfig]:
    """The settings and (empty) directory of a new run."""
    cfg = RunConfig.create(
        algo=args.algo, env_id=args.env, config_file=args.config, timesteps=args.timesteps,
        n_envs=args.n_envs, seed=args.seed, eval_freq=args.eval_freq, eval_episodes=args.eval_episodes,
        save_freq=args.save_freq, compare_episodes=args.compare_episodes, device=args.device,
        workers=args.workers, command=command_line(),
    )  # fmt: skip
    check_ray(args, cfg)
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    path = (args.out or Path("runs") / f"{cfg.algo}-{env_name(cfg.env_id)}-s{cfg.seed}-{stamp}").resolve()
    if path.exists() and any(path.iterdir()):
        raise UsageError(f"--out {path} exists and is not empty: use --resume {path} or another --out")
    path.mkdir(parents=True, exist_ok=True)
    return RunDirectory(path), cfg


def resumed_run(args: argparse.Namespace) -> tuple[RunDirectory, RunConfig, dict]:
    """The directory, settings (with the options a resumed run may change) and state of --resume DIR."""
    run_dir = RunDirectory(args.resume.resolve())
    cfg = RunConfig.load(RunDirectory(args.resume))
    given = {"--algo": args.algo, "--env": args.env, "--seed": args.seed, "--n-envs": args.n_envs,
             "--config": args.config, "--out": args.out, "--workers": args.workers}  # fmt: skip
    cfg.check_unchanged(given, args.resume)
    check_ray(args, cfg)
    cfg = cfg.resumed(timesteps=args.timesteps, device=args.device, compare_episodes=args.compare_episodes)
    try:
        state = run_dir.read_state()
    except RunFileError as exc:
        raise UsageError(
            f"--resume {run_dir.path}: {exc}; restore it, or start a new run with another --out"
        ) from None
    return run_dir, cfg, state


def train(args: argparse.Namespace) -> int:
    import torch

    torch.set_num_threads(max(1, args.torch_threads))
    import beam_env  # noqa: F401 - registers the env ids

    # ------------------------------------------------------------------ open the run
    resuming, segment = args.resume is not None, 0
    if resuming:
        run_dir, cfg, state = resumed_run(args)
        if not state.get("checkpoint"):  # stopped before its first checkpoint: start it over
            again = "restarting the run from step 0 with its config.yml"
            print(f"{run_dir.path}: no complete checkpoint yet; {again}")
            run_dir.remove_models()
            state, resuming = RunDirectory.new_state(), False
        elif int(state["checkpoint"]["num_timesteps"]) >= cfg.n_timesteps:
            done = int(state["checkpoint"]["num_timesteps"])
            outputs = [run_dir.learning_curve_file] + [run_dir.comparison_file] * (cfg.compare_episodes > 0)
            if state.get("status") == "finished" and not all(p.is_file() for p in outputs):
                print(f"{run_dir.path}: trained; completing the final comparison and learning curve")
                report(run_dir, cfg, state)
            else:
                print(
                    f"{run_dir.path}: already trained for {done:,d} of {cfg.n_timesteps:,d} steps; "
                    f"pass a larger --timesteps to train on"
                )
            return ship_if_asked(args, run_dir, cfg, state)
        else:
            segment = int(state.get("segments", 1))
    else:
        run_dir, cfg = new_run(args)
        state = RunDirectory.new_state()
    run_dir.write_config(cfg.to_dict(), cfg.env_id, cfg.hyperparams)
    if cfg.algo == "es":  # evolution strategies: its own learner, the same report
        from beam_agents.training import es_run
        from beam_agents.workers import make_executor

        workers = int(cfg.hyperparams.get("workers", 1))
        executor = make_executor(workers, args.ray_address) if args.ray_address else None
        try:
            es_run.learn(run_dir, cfg, state, resuming, executor=executor)
        finally:
            if executor is not None:
                executor.shutdown()
        report(run_dir, cfg, state)
        return ship_if_asked(args, run_dir, cfg, state)

    # ------------------------------------------------------------------ build
    from stable_baselines3.common.callbacks import CallbackList

    from beam_agents.training.callbacks import AtomicCheckpoint, GracefulInterrupt, TimestepEval
    from beam_agents.training.envs import make_eval_env
    from beam_agents.training.learning_curve import plot_learning_curve
    from beam_agents.training.model import build_model, make_logger

    model, venv = build_model(cfg, run_dir, state if resuming else None, dummy_vec_env=args.dummy_vec_env)
    repeat = cfg.action_repeat
    setattr(model, REPEAT_ATTRIBUTE, repeat)  # saved in every zip of the run (sb3_policy reads it)
    setattr(model, ENV_ATTRIBUTE, cfg.env_id)  # so is the env it is made for
    logger, formats = make_logger(run_dir, segment)
    model.set_logger(logger)
    interrupt = GracefulInterrupt(run_dir, cfg.n_envs)
    eval_env = make_eval_env(cfg, cfg.eval_episodes, venv)
    evaluation = TimestepEval(eval_env, run_dir, state, cfg.eval_episodes, cfg.eval_freq, interrupt)
    checkpoint = AtomicCheckpoint(venv, run_dir, state, cfg.save_freq, interrupt)
    start_steps = int(model.num_timesteps)
    state.update(status="running", segments=segment + 1)
    run_dir.write_state(state)
    held = f" (decisions, {repeat} env steps each)" if repeat > 1 else ""
    print(
        f"{'resuming' if resuming else 'training'} {cfg.algo.upper()} on {cfg.env_id} "
        f"from {start_steps:,d} to {cfg.n_timesteps:,d} steps{held} with {cfg.n_envs} envs -> {run_dir.path}"
    )
    if "tensorboard" not in formats:
        print("  (tensorboard is not installed: logs are CSV, logs/segment-*/progress.csv)")

    # ------------------------------------------------------------------ learn
    t0 = time.perf_counter()
    aborted = False
    try:
        model.learn(
            total_timesteps=cfg.n_timesteps - start_steps,
            callback=CallbackList([interrupt, evaluation, checkpoint]),
            reset_num_timesteps=not resuming,
            progress_bar=not args.no_progress,
        )
    except KeyboardInterrupt:
        aborted = True
    wall = time.perf_counter() - t0
    state["wall_s"] = float(state.get("wall_s") or 0.0) + wall
    steps = int(model.num_timesteps) - start_steps
    resume = f"python train.py --resume {shlex.quote(str(run_dir.path))}"
    if aborted:
        state["status"] = "aborted"
        run_dir.write_state(state)
        print(
            f"\naborted: the last complete checkpoint ({state['num_timesteps']:,d} steps) is kept; "
            f"continue with: {resume}",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    if interrupt.stopped:
        checkpoint.save_now("interrupted")
        plot_learning_curve(run_dir, f"{cfg.algo.upper()} on {cfg.env_id} (interrupted)", repeat=repeat)
        print(
            f"\ninterrupted at {model.num_timesteps:,d} of {cfg.n_timesteps:,d} steps; checkpoint saved.\n"
            f"continue with: {resume}"
        )
        return EXIT_INTERRUPTED
    if evaluation.evaluations_timesteps[-1:] != [int(model.num_timesteps)]:
        evaluation.evaluate_now()  # the final model takes part in the choice of the best
    checkpoint.save_now("finished")
    state["steps_per_s"] = steps / wall if wall > 0 else None
    run_dir.write_state(state)
    held = f" of {repeat} env steps each" if repeat > 1 else ""
    print(
        f"\ntrained {steps:,d} steps{held} in {wall / 60:.1f} min ({steps / max(wall, 1e-9):,.0f} steps/s); "
        f"best evaluation return {state.get('best_mean_reward') or float('nan'):.3f} "
        f"at {state.get('best_timesteps', 0):,d} steps"
    )

    # ------------------------------------------------------------------ report
    report(run_dir, cfg, state)
    return ship_if_asked(args, run_dir, cfg, state)


def report(run_dir: RunDirectory, cfg: RunConfig, state: dict) -> None:
    """The comparison on the validation seeds (comparison.json) and learning_curve.png (again by
    --resume if they were interrupted)."""
    from beam_agents.training.comparison import final_comparison, print_comparison
    from beam_agents.training.learning_curve import plot_learning_curve
    from beam_env import V1_ENV_IDS, VIBRATION_ENV_IDS

    reference = None
    if cfg.compare_episodes > 0:
        results = final_comparison(run_dir, cfg)
        print_comparison(results)
        evaluation = results["baseline_on_evaluation_seeds"]["mean_return"]
        reference = {"baseline (the same evaluation seeds)": evaluation}
    title = f"{cfg.algo.upper()} on {cfg.env_id}"
    if cfg.algo == "es":
        from beam_agents.training.es_run import plot_es_curve

        png = plot_es_curve(run_dir, title)
        files = "es_best_model.json, es_model.json, es_state.json, config.yml"
    else:
        png = plot_learning_curve(run_dir, title, reference, cfg.action_repeat)
        files = "best_model.zip (+ best_model_vecnormalize.json), model.zip, config.yml"
    print(f"\nrun directory: {run_dir.path}")
    print(f"  {files}" + (f", {png.name}" if png else ""))
    # the vibration tier's study compares with best-fixed on seeds 100-139; the -v0 results use 100-119
    others, seeds = (
        ("best-fixed,baseline", "100-139")
        if cfg.env_id in (*VIBRATION_ENV_IDS, *V1_ENV_IDS)
        else ("baseline", "100-119")
    )
    evaluate = "beam-env-evaluate" if installed() else "python evaluate.py"
    print(
        f"held-out results: {evaluate} --env {cfg.env_id} "
        f"--policies {shlex.quote(str(run_dir.path))},{others} --seeds {seeds}"
    )


def ship_if_asked(args: argparse.Namespace, run_dir: RunDirectory, cfg: RunConfig, state: dict) -> int:
    if args.ship:
        from beam_agents.training.es_run import ship_es
        from beam_agents.training.ship import ship

        resumed_with = command_line() if "--resume" in sys.argv else None
        paths = (
            ship_es(run_dir, cfg, resumed_with)
            if cfg.algo == "es"
            else ship(run_dir, cfg, state, resumed_with)
        )
        for path in paths:
            print(f"shipped: {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        return train(args)
    except UsageError as exc:
        print(f"train.py: error: {exc}", file=sys.stderr)
        return 2
    except ModelFileError as exc:  # names the file and what was expected
        print(f"train.py: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # outside training (setup, the final comparison): nothing half-written
        print("\ntrain.py: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
