"""Evaluate policies on a beam_env environment, seed by seed, and compare them with the baseline.

    python evaluate.py --env beam_env/SlidingMassBeam-v0 --policies fixed,best-fixed,baseline,oracle \\
        --seeds 100-119 --json results.json

For every policy and seed it runs one episode (``env.reset(seed=seed)``, then ``policy.reset(env)``
and ``policy.predict`` until the episode ends) and records the return, the tip deflection and x0.
It prints a table (mean return with a 95% interval; RMS and peak tip deflection; each policy's paired
difference from the reference policy, ``baseline`` unless ``--reference`` says otherwise, with its
95% interval), saves time-history plots of x0(t) in dm and the tip deflection in cm (the paper's
Fig 5 style) for the first seed, and writes JSON::

    {"env": ENV_ID, "seeds": [...],
     "policies": {NAME: {"returns": [...], "mean_return": ..., "rms_tip": ..., "max_tip": ...}}}

(plus further keys; lengths in metres). A learned agent is evaluated on the env it was trained for:
the env keywords of its run's ``config.yml`` or provenance JSON (recorded per policy as
``env_kwargs`` and ``trained_env_kwargs``); ``--env-kwargs`` / ``--scenario`` that would change that
env are an error. When every agent was trained on the same env, all policies run on it (so the paired
differences compare like with like). Seeds: ``A-B`` is the inclusive range, ``A,B,C`` a list, and
the two combine (``1-3,10``). Policy names: see ``agents.registry`` (``--list`` prints them).
``--scenario`` picks a registered scenario, ``--scenario-kwargs`` replaces some of its fields and
``--env-kwargs`` passes keywords to ``gym.make``, e.g. the headroom study's 1.5 kg counterweight::

    python evaluate.py --policies fixed,best-fixed,baseline,oracle --seeds 100-119 \\
        --env-kwargs '{"params": {"block_mass_per_length": 30, "block_length": 0.05}}'

"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from agents.evaluation import mean_ci, paired_difference, run_episode

__all__ = ["mean_ci", "paired_difference", "run_episode", "summarize"]  # the benchmarks import these


# ---------------------------------------------------------------------- arguments
def parse_seeds(text: str) -> list[int]:
    """``"100-119"`` (inclusive), ``"1,2,5"`` or a mix (``"1-3,10"``) as a list of ints."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            raise ValueError(f"empty entry in the seed list {text!r}")
        if "-" in part[1:]:
            cut = part.index("-", 1)
            a, b = part[:cut], part[cut + 1 :]
            try:
                lo, hi = int(a), int(b)
            except ValueError:
                raise ValueError(f"a seed range must be A-B with integers A <= B, got {part!r}") from None
            if hi < lo:
                raise ValueError(f"a seed range must be A-B with A <= B, got {part!r}")
            seeds.extend(range(lo, hi + 1))
        else:
            try:
                seeds.append(int(part))
            except ValueError:
                raise ValueError(f"a seed must be an integer, got {part!r}") from None
    if any(s < 0 for s in seeds):
        raise ValueError(f"seeds must be >= 0, got {text!r}")
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"the seeds repeat: {text!r}")
    return seeds


def make_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter
    )
    p.add_argument("--env", default="beam_env/SlidingMassBeam-v0", help="environment id")
    p.add_argument(
        "--policies",
        default="fixed,baseline,ppo,sac",
        help="comma-separated names (default: the shipped agents against the baseline and the fixed policy)",
    )
    p.add_argument("--seeds", default="100-119", help="A-B (inclusive), A,B,C or a mix")
    p.add_argument("--scenario", default=None, help="a registered scenario (default: the env's default)")
    p.add_argument(
        "--env-kwargs",
        default=None,
        metavar="JSON",
        help='keywords of gym.make, a JSON object; "options" and "params" are\n'
        "PhysicsOptions and BeamParams.paper() fields, e.g.\n"
        '\'{"actuator_speed": 2.0, "options": {"coriolis": true}}\'',
    )
    p.add_argument(
        "--scenario-kwargs",
        default=None,
        metavar="JSON",
        help="fields of the scenario to replace, a JSON object, e.g. '{\"payloads\": [0, 0.5, 1]}'",
    )
    p.add_argument("--reference", default="baseline", help="the policy the paired differences are taken from")
    p.add_argument("--json", default=None, metavar="PATH", help="write the results here")
    p.add_argument("--plots", default="runs/evaluate", metavar="DIR", help="where the time-history plots go")
    p.add_argument("--no-plots", action="store_true", help="save no plots")
    p.add_argument(
        "--trust-pickle",
        action="store_true",
        help="let model files given as paths unpickle what they carry (runs their code: only for\n"
        "files you trust; without it anything that needs a pickle is refused)",
    )
    p.add_argument("--list", action="store_true", help="list the policies, envs and scenarios and exit")
    return p


def env_kwargs(
    env_json: str | None, scenario: str | None, scenario_json: str | None, env_id: str | None = None
) -> dict:
    """The keywords of gym.make from the command line (ValueError with the reason if they are bad).

    ``--scenario-kwargs`` replaces fields of ``--scenario``, or of the env's default scenario.
    """
    import dataclasses

    import gymnasium as gym

    from beam_env.envs.scenarios import DEFAULT_SCENARIO, get_scenario
    from beam_env.physics import BeamParams, PhysicsOptions

    def obj(text: str | None, flag: str) -> dict:
        if not text:
            return {}
        try:
            value = json.loads(text)
        except json.JSONDecodeError as e:
            raise ValueError(f"{flag} is not valid JSON: {e}") from None
        if not isinstance(value, dict):
            raise ValueError(f"{flag} must be a JSON object, got {text!r}")
        return value

    kwargs = obj(env_json, "--env-kwargs")
    if "scenario" in kwargs:
        raise ValueError("give the scenario with --scenario (and --scenario-kwargs), not in --env-kwargs")
    if isinstance(kwargs.get("options"), dict):
        kwargs["options"] = PhysicsOptions(**kwargs["options"])
    if isinstance(kwargs.get("params"), dict):
        kwargs["params"] = BeamParams.paper(**kwargs["params"])
    if "x0_bounds" in kwargs:
        kwargs["x0_bounds"] = tuple(kwargs["x0_bounds"])
    changes = obj(scenario_json, "--scenario-kwargs")
    if changes:
        if scenario is None and env_id is not None:
            from gymnasium.envs.registration import load_env_creator

            cls = load_env_creator(gym.spec(env_id).entry_point)
            scenario = getattr(cls, "default_scenario", DEFAULT_SCENARIO)
        base = get_scenario(scenario or DEFAULT_SCENARIO)
        for key, value in changes.items():
            if key == "options" and isinstance(value, dict):
                changes[key] = PhysicsOptions(**value)
            elif isinstance(value, list):
                changes[key] = tuple(value)
        kwargs["scenario"] = dataclasses.replace(base, name=f"{base.name}+", **changes)
    elif scenario is not None:
        kwargs["scenario"] = scenario
    return kwargs


def _plain_kwargs(kwargs: dict) -> dict:
    """Keywords from a config (YAML / JSON values) as gym.make takes them (as :func:`env_kwargs` does)."""
    from beam_env.physics import BeamParams, PhysicsOptions

    out = dict(kwargs)
    if isinstance(out.get("options"), dict):
        out["options"] = PhysicsOptions(**out["options"])
    if isinstance(out.get("params"), dict):
        out["params"] = BeamParams.paper(**out["params"])
    if isinstance(out.get("x0_bounds"), list):
        out["x0_bounds"] = tuple(out["x0_bounds"])
    return out


def agent_env(env_id: str, name: str, trained: dict, asked: dict):
    """The env an agent was trained for (``gym.make(env_id, **trained)``), checked against what the
    command line asks for (``asked``: keywords of :func:`env_kwargs`).

    Raises:
        ValueError: ``asked`` would change the agent's env (naming the settings that differ).
    """
    import dataclasses

    import gymnasium as gym

    try:
        env = gym.make(env_id, **_plain_kwargs(trained))
    except (TypeError, ValueError) as e:
        raise ValueError(f"policy {name!r}: cannot make the env it was trained on ({trained}): {e}") from None
    if not asked:
        return env
    try:
        wanted = gym.make(env_id, **{**_plain_kwargs(trained), **asked})
    except (TypeError, ValueError) as e:
        env.close()
        raise ValueError(f"cannot make {env_id}: {e}") from None
    a, b = getattr(env.unwrapped, "config", None), getattr(wanted.unwrapped, "config", None)
    wanted.close()
    if a != b:
        env.close()
        if dataclasses.is_dataclass(a) and type(a) is type(b):
            diff = [
                f"{f.name} ({getattr(a, f.name)!r:.60} trained, {getattr(b, f.name)!r:.60} asked)"
                for f in dataclasses.fields(a)
                if getattr(a, f.name) != getattr(b, f.name)
            ]
        else:
            diff = ["its keywords"]
        raise ValueError(
            f"policy {name!r} was trained on {env_id} with {trained or 'its default keywords'}; "
            f"--env-kwargs / --scenario / --scenario-kwargs would change that env in {'; '.join(diff)}: "
            f"leave them out (each agent is evaluated on the env it was trained for) or give the trained "
            f"values"
        )
    return env


def check_writable(path: Path) -> None:
    """ValueError unless a file can be written at ``path`` (checked before any episode runs)."""
    import tempfile

    if path.is_dir():
        raise ValueError(f"{path} is a directory; expected the path of a JSON file")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, prefix=f".{path.name}.", suffix=".check"):
            pass
    except OSError as e:
        raise ValueError(f"cannot write {path} ({e.strerror or e})") from None
    if path.exists() and not os.access(path, os.W_OK):
        raise ValueError(f"cannot write {path} (permission denied)")


def summarize(episodes: list[dict]) -> dict:
    returns = np.array([e["return"] for e in episodes])
    tips = [e["tip"][1:] for e in episodes]  # the outputs after each step (as the rewards)
    mean, half = mean_ci(returns)
    all_tips = np.concatenate(tips)
    return {
        "returns": returns.tolist(),
        "mean_return": mean,
        "rms_tip": float(np.sqrt(np.mean(all_tips**2))),
        "max_tip": float(np.max(np.abs(all_tips))),
        "ci95_return": [mean - half, mean + half],
        "rms_tip_per_seed": [float(np.sqrt(np.mean(t**2))) for t in tips],
        "max_tip_per_seed": [float(np.max(np.abs(t))) for t in tips],
        "x0_final_per_seed": [float(e["x0"][-1]) for e in episodes],
    }


# ---------------------------------------------------------------------- output
def print_table(results: dict, reference: str | None) -> None:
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


def save_plot(histories: dict[str, dict], env_id: str, seed: int, out_dir: Path) -> Path:
    """x0(t) in dm and the tip deflection in cm for each policy (the paper's Fig 5 style), and the tip's
    vibration about its quasi-static equilibrium in mm (what the vibration tier scores)."""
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
    fig.tight_layout()
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{env_id.split('/')[-1]}_seed{seed}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def save_bar_chart(results: dict[str, dict], env_id: str, out_dir: Path) -> Path:
    """Mean return of each policy with its 95% interval."""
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
    fig.tight_layout()
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{env_id.split('/')[-1]}_returns.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# ---------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    parser = make_parser()
    args = parser.parse_args(argv)

    import gymnasium as gym

    import beam_env  # noqa: F401 - registers the environments
    from agents.registry import POLICIES, load_policy
    from beam_env.envs.scenarios import SCENARIOS

    env_ids = sorted(k for k in gym.registry if k.startswith("beam_env/"))
    if args.list:
        print("policies:", ", ".join(POLICIES))
        print("envs:", ", ".join(env_ids))
        print("scenarios:", ", ".join(sorted(SCENARIOS)))
        return 0

    # 1. the environment, the seeds and the policies (every error before any episode runs)
    if args.env not in env_ids:
        parser.error(f"unknown env id {args.env!r}; valid env ids: {', '.join(env_ids)}")
    if args.scenario is not None and args.scenario not in SCENARIOS:
        parser.error(f"unknown scenario {args.scenario!r}; registered: {', '.join(sorted(SCENARIOS))}")
    try:
        seeds = parse_seeds(args.seeds)
    except ValueError as e:
        parser.error(f"--seeds: {e}")
    if args.json:
        try:
            check_writable(Path(args.json))
        except ValueError as e:
            parser.error(f"--json: {e}")
    names = [n.strip() for n in args.policies.split(",") if n.strip()]
    if not names:
        parser.error("--policies: give at least one policy name")
    if len(set(names)) != len(names):
        parser.error(f"--policies: a name repeats in {args.policies!r}")
    try:
        trust = {"trust_pickle": True} if args.trust_pickle else {}
        policies = {
            name: load_policy(name, args.env, **(trust if Path(name).exists() else {})) for name in names
        }
    except ValueError as e:
        parser.error(f"--policies: {e}")
    reference = args.reference if args.reference in policies else None
    if reference is None:
        print(f"note: the reference policy {args.reference!r} is not evaluated; no paired differences")

    try:
        kwargs = env_kwargs(args.env_kwargs, args.scenario, args.scenario_kwargs, args.env)
        env = gym.make(args.env, **kwargs)
    except (TypeError, ValueError) as e:
        parser.error(f"cannot make {args.env}: {e}")
    # learned agents run on the env they were trained for (their run's config or provenance JSON)
    user_json = json.loads(args.env_kwargs or "{}")
    if args.scenario is not None:
        user_json["scenario"] = args.scenario
    if args.scenario_kwargs:
        user_json["scenario_kwargs"] = json.loads(args.scenario_kwargs)
    asked_json = dict(user_json)
    trained = {
        n: dict(p.env_kwargs) for n, p in policies.items() if isinstance(getattr(p, "env_kwargs", None), dict)
    }
    envs: dict[str, object] = {}
    try:
        for n, t in trained.items():
            envs[n] = agent_env(args.env, n, t, kwargs)
    except ValueError as e:
        parser.error(str(e))
    configs = [getattr(e.unwrapped, "config", None) for e in envs.values()]
    if trained and all(c == configs[0] for c in configs):
        shared = next(iter(trained.values()))
        if shared:  # every policy runs on the agents' env, so the paired differences compare like with like
            env.close()
            env = envs[next(iter(envs))]
            asked_json = {**shared, **asked_json}
    elif trained:
        print("note: the agents were trained on different env settings; each runs on its own env")
    run_kwargs = {n: ({**trained[n], **user_json} if n in trained else asked_json) for n in policies}
    scenario = env.unwrapped.scenario.name

    # 2. the episodes
    print(f"{args.env} (scenario {scenario!r}), {len(seeds)} seeds {seeds[0]}..{seeds[-1]}")
    histories: dict[str, dict] = {}
    results: dict[str, dict] = {}
    for name, policy in policies.items():
        t0 = time.perf_counter()
        episodes = [run_episode(envs.get(name, env), policy, seed) for seed in seeds]
        results[name] = summarize(episodes)
        results[name]["wall_time_s"] = time.perf_counter() - t0
        # env steps each decision holds its action (agents trained through ActionRepeat; else 1)
        results[name]["action_repeat"] = int(getattr(policy, "action_repeat", 1))
        results[name]["env_kwargs"] = run_kwargs[name]  # the env keywords this policy ran with
        if name in trained:
            results[name]["trained_env_kwargs"] = trained[name]
        histories[name] = episodes[0]
        print(f"  {name}: {len(seeds)} episodes in {results[name]['wall_time_s']:.1f} s", flush=True)

    # 3. paired differences from the reference, the table
    if reference:
        for r in results.values():
            r["diff_vs_reference"] = paired_difference(r["returns"], results[reference]["returns"])
            r["diff_vs_reference"]["reference"] = reference
    print()
    print_table(results, reference)

    # 4. the JSON and the plots
    if args.json:
        out = {
            "env": args.env,
            "seeds": seeds,
            "policies": results,
            "scenario": scenario,
            "env_kwargs": json.loads(args.env_kwargs or "{}"),
            "scenario_kwargs": json.loads(args.scenario_kwargs or "{}"),
            "reference": reference,
            "units": {"rms_tip": "m", "max_tip": "m", "returns": "sum of rewards -(tip/y_ref)^2"},
            "y_ref": env.unwrapped.y_ref,
            "command": shlex.join(["python", "evaluate.py", *(sys.argv[1:] if argv is None else argv)]),
        }
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")
        print(f"\nwrote {args.json}")
    if not args.no_plots:
        path = save_plot(histories, args.env, seeds[0], Path(args.plots))
        print(f"saved {path}")
        print(f"saved {save_bar_chart(results, args.env, Path(args.plots))}")
    for e in {id(e): e for e in [env, *envs.values()]}.values():
        e.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
