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
the two combine (``1-3,10``). Policy names: see ``beam_agents.registry`` (``--list`` prints them).
``--scenario`` picks a registered scenario, ``--scenario-kwargs`` replaces some of its fields and
``--env-kwargs`` passes keywords to ``gym.make``, e.g. the headroom study's 1.5 kg counterweight::

    python evaluate.py --policies fixed,best-fixed,baseline,oracle --seeds 100-119 \\
        --env-kwargs '{"params": {"block_mass_per_length": 30, "block_length": 0.05}}'

"""

from __future__ import annotations

import argparse
import functools
import json
import shlex
import sys
import time
from pathlib import Path

from beam_agents.evaluation.args import check_writable, parse_seeds
from beam_agents.evaluation.envs import env_kwargs, policy_envs
from beam_agents.evaluation.episodes import episode_in_worker, paired_difference, run_episode, summarize
from beam_agents.evaluation.report import print_table, save_bar_chart, save_plot
from beam_agents.workers import make_executor


# ---------------------------------------------------------------------- arguments
def make_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter
    )
    p.add_argument("--env", default="beam_env/SlidingMassBeam-v0", help="environment id")
    p.add_argument(
        "--policies",
        default=None,
        help="comma-separated names or model paths, each optionally as LABEL=NAME_OR_PATH (default: the "
        "fixed policy, the baseline and the agents shipped for the env: ppo, sac, es)",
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
    p.add_argument(
        "--workers",
        type=int,
        default=1,
        help="run the policy x seed episodes in this many processes (default 1: in this one)",
    )
    p.add_argument(
        "--ray-address",
        default=None,
        metavar="ADDR",
        help="run the episodes as Ray tasks on this cluster (auto, host:6379, or local: a Ray on this "
        "machine with --workers CPUs); a task whose worker is lost runs again (pip install '.[ray]')",
    )
    p.add_argument("--list", action="store_true", help="list the policies, envs and scenarios and exit")
    return p


# ---------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    parser = make_parser()
    args = parser.parse_args(argv)

    import gymnasium as gym

    import beam_env  # noqa: F401 - registers the environments
    from beam_agents.registry import POLICIES, load_policy, shipped_agents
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
    if args.policies is None:
        args.policies = ",".join(["fixed", "baseline", *shipped_agents(args.env)])
    entries = [n.strip() for n in args.policies.split(",") if n.strip()]
    # LABEL=SOURCE reports the policy SOURCE (a name or a path) under LABEL
    sources = dict(e.split("=", 1) if "=" in e else (e, e) for e in entries)
    names = list(sources)
    if not names:
        parser.error("--policies: give at least one policy name")
    if len(names) != len(entries) or not all(names) or not all(sources.values()):
        parser.error(f"--policies: a name repeats or is empty in {args.policies!r}")
    try:
        trust = {"trust_pickle": True} if args.trust_pickle else {}
        policies, trusted = {}, {}
        for name, source in sources.items():
            trusted[name] = trust if Path(source).exists() else {}
            policies[name] = load_policy(source, args.env, **trusted[name])
            if source != name:
                policies[name].name = name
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
    try:
        where = policy_envs(args.env, policies, env, kwargs, user_json)
    except ValueError as e:
        parser.error(str(e))
    if where.mixed:
        print("note: the agents were trained on different env settings; each runs on its own env")
    env = where.env
    scenario = env.unwrapped.scenario.name

    # 2. the episodes: here, or every (policy, seed) at once in worker processes or Ray tasks
    try:
        executor = make_executor(args.workers, args.ray_address)
    except ValueError as e:
        parser.error(str(e))
    print(f"{args.env} (scenario {scenario!r}), {len(seeds)} seeds {seeds[0]}..{seeds[-1]}")
    pending = {}
    if executor is not None:
        for name in policies:
            source = sources[name]  # a model path made absolute: a worker's directory may be another
            source = str(Path(source).resolve()) if Path(source).exists() else source
            make = functools.partial(load_policy, source, args.env, **trusted[name])
            spec = where.of(name).spec
            pending[name] = [executor.submit(episode_in_worker, make, spec, s, name) for s in seeds]
    histories: dict[str, dict] = {}
    results: dict[str, dict] = {}
    for name, policy in policies.items():
        t0 = time.perf_counter()
        if executor is None:
            episodes = [run_episode(where.of(name), policy, seed) for seed in seeds]
        else:  # finished episodes are kept; Ray runs a task again whose worker was lost
            episodes = [future.result() for future in pending[name]]
        results[name] = summarize(episodes)
        results[name]["wall_time_s"] = time.perf_counter() - t0
        # env steps each decision holds its action (agents trained through ActionRepeat; else 1)
        results[name]["action_repeat"] = int(getattr(policy, "action_repeat", 1))
        results[name]["env_kwargs"] = where.run_kwargs[name]  # the env keywords this policy ran with
        if name in where.trained:
            results[name]["trained_env_kwargs"] = where.trained[name]
        histories[name] = episodes[0]
        print(f"  {name}: {len(seeds)} episodes in {results[name]['wall_time_s']:.1f} s", flush=True)

    if executor is not None:
        executor.shutdown()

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
    where.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
